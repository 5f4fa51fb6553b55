# Casagrande's direct shear test of the study (seed §2): ~3600 glass beads of 3.0 ± 0.1 mm in a
# 60 mm cylindrical split box (physics.md), CTC2 linear spring, dry, c = 0.600, σ = 120 kPa,
# sheared to δℓ = 6 mm. Every key: docs/scene-reference.md.
name: casagrande
gravity: [0, 0, -9.81]
time_step: 1.0e-6          # s, seed §2.2
skin: 0.3e-3               # m, a tenth of a bead

materials:
  glass: {density: 2546, young: 62.0e9, poisson: 0.25}   # seed §2.2 and Table 1
  steel: {density: 7800, young: 200.0e9, poisson: 0.3}   # walls, seed Table 1

# Friction: Coulomb's cap on a Cundall–Strack tangential spring, not the study's eq. 7. Eq. 7 has no
# memory, and at dt = 1e-6 s its viscous branch can only be integrated with an effective K_t of
# m_t/dt ≈ 1 N s/m instead of 0.6e6: a loaded packing then creeps as if frictionless (c ≈ 0.604 for
# every preparation friction, τ/σ ≈ 0.27). docs/validation.md, part 2; `--set laws.tangential=regularized`
# runs eq. 7 as written.
laws: {normal: linear, tangential: spring, cohesion: none}

# seed Table 1; restitution is not given by the study: 0.5 (a choice, docs/physics.md)
interactions:
  - {materials: [glass, glass], friction: 0.3, restitution: 0.5, normal_stiffness: 1.0e6, tangential_viscosity: 0.6e6}
  - {materials: [glass, steel], friction: 0.15, restitution: 0.5, normal_stiffness: 1.0e6, tangential_viscosity: 0.6e6}

direct_shear:
  box: {diameter: 0.060, height: 0.110, ring_thickness: 0.010, split_gap: 0.3e-3, material: steel}
  sample: {count: 3600, material: glass, diameter: {min: 2.9e-3, max: 3.1e-3}, seed: 1}
  normal_stress: 120.0e3     # Pa
  lid: {mass: 0.1, damping: 0.0}
  # c = 0.600: the study's Figures 2-4. Poured with the real friction the sample is looser
  # (≈ 0.56): the search lowers the friction while pouring and loading (seed §2.2), from a first
  # try of 0.02 (0.03 gave 0.597, docs/validation.md, part 2).
  preparation: {target_solid_fraction: 0.600, friction: 0.02, tolerance: 0.001, max_trials: 10, max_friction: 0.1, compaction_speed: 0.05,
                cache: results/samples}
  equilibrium: {kinetic_ratio: 1.0e-4, lid_speed: 1.0e-4, load_tolerance: 0.01, check_every: 1000, max_duration: 1.0,
                compaction_factor: 10}
  # V_shear: I ≈ 3e-4 (physics.md); the shear may take its own time_step and skin (the same sample)
  shear: {velocity: 0.02, displacement: 6.0e-3, time_step: 1.0e-6, skin: 0.3e-3}

output:
  series_every: 1000         # steps: every 20 µm of shear
  snapshot_every: 100000     # steps: every 2 mm of shear
