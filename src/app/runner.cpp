#include "sable/app/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "sable/io/progress.hpp"
#include "sable/core/error.hpp"
#include "sable/io/checkpoint.hpp"
#include "sable/io/output_dir.hpp"
#include "sable/io/run_driver.hpp"
#include "sable/io/series_writer.hpp"
#include "sable/io/snapshot.hpp"
#include "sable/sim/time_step.hpp"

namespace sable {

void check_time_step(const Scene& scene, bool allow_unstable) {
  if (!allow_unstable) check_stable_step(scene.system, scene.system.dt, scene.file, "time_step", "--allow-unstable-dt");
}

void apply_stage(const Scene& scene, std::size_t k, Simulation& sim) {
  const Stage& st = scene.stages[k];
  System& sys = sim.system();
  sys.pair_properties = st.interactions ? *st.interactions : scene.base_interactions;
  sys.rebind_laws(scene.file + ": stages." + std::to_string(k) + ".interactions");
  for (auto& w : sys.walls) {
    const auto it = st.wall_motions.find(w.name);
    if (it != st.wall_motions.end()) {
      w.motion = it->second;
      if (std::holds_alternative<LoadControl>(w.motion)) w.velocity = {};
    }
  }
  if (st.gravity) sys.gravity = *st.gravity;
  sim.start_stage();
}

namespace {

// Steps between two progress lines (each measures the state).
constexpr std::int64_t kProgressEvery = 200;

std::vector<Column> series_columns(const System& sys) {
  std::vector<Column> c = {
      {"step", "-"}, {"time", "s"}, {"stage", "-"},
      {"kinetic_energy", "J"}, {"rotational_energy", "J"}, {"elastic_energy", "J"}, {"gravity_potential", "J"},
      {"dissipated_damping", "J"}, {"dissipated_friction", "J"}, {"work_cohesion", "J"}, {"work_walls", "J"},
      {"energy_balance", "J"}, {"contacts", "-"}, {"wall_contacts", "-"}, {"cohesive_pairs", "-"},
      {"coordination", "-"}, {"mean_normal_force", "N"}, {"max_cohesion_force", "N"}, {"max_overlap_ratio", "-"},
      {"max_speed", "m/s"}, {"packing_step", "s"}, {"rank_imbalance", "-"}, {"ghost_fraction", "-"}};
  for (const auto& w : sys.walls) {
    for (const char* a : {"x", "y", "z"}) c.push_back({w.name + "_force_" + a, "N"});
    for (const char* a : {"x", "y", "z"}) c.push_back({w.name + "_displacement_" + a, "m"});
  }
  return c;
}

std::vector<double> series_row(const System& sys, std::size_t stage, const Measurement& m, const HaloStats& halo) {
  const auto& e = m.energy;
  const auto& c = m.contacts;
  std::vector<double> r = {static_cast<double>(sys.step), sys.time, static_cast<double>(stage),
                           e.kinetic_translational, e.kinetic_rotational, e.elastic, e.gravity_potential,
                           e.dissipated_damping, e.dissipated_friction, e.work_cohesion, e.work_walls, e.balance(),
                           static_cast<double>(c.pair_contacts), static_cast<double>(c.wall_contacts),
                           static_cast<double>(c.cohesive_pairs), c.coordination(), c.mean_normal_force,
                           c.max_cohesion_force, c.max_overlap_ratio, m.max_speed, c.packing_step, halo.imbalance, halo.ghost_fraction};
  for (const auto& w : sys.walls) {
    for (int a = 0; a < 3; ++a) r.push_back(w.force[a]);
    for (int a = 0; a < 3; ++a) r.push_back(w.displacement[a]);
  }
  return r;
}


int max_contacts(const System& sys) {
  std::int32_t z = 0;
  for (std::size_t i = 0; i < sys.particles.owned(); ++i) z = std::max(z, sys.particles.contact_count[i]);
  return static_cast<int>(sys.comm.max(static_cast<std::int64_t>(z)));
}

// One row per step of this run, its phase seconds; one file per rank.
void write_step_times(const std::string& dir, const Comm& comm, const std::vector<PhaseTimer>& steps) {
  std::string text = "# sable run --step-times: each step's seconds in each phase on rank " + std::to_string(comm.rank()) +
                     " of " + std::to_string(comm.size()) + "\nstep";
  for (const auto name : kPhaseNames) {
    text += ',';
    text += name;
  }
  text += "\n";
  char cell[32];
  for (std::size_t k = 0; k < steps.size(); ++k) {
    text += std::to_string(k + 1);
    for (std::size_t q = 0; q < kPhaseNames.size(); ++q) {
      std::snprintf(cell, sizeof cell, ",%.9g", steps[k].seconds(static_cast<Phase>(q)));
      text += cell;
    }
    text += "\n";
  }
  write_file_atomically(dir + "/step_times.rank" + std::to_string(comm.rank()) + ".csv", text);
}

// From the start (resuming false) or from a restored state whose stage settings are applied.
RunSummary run_from(const Scene& scene, Simulation& sim, const RunOptions& opt, const RunPosition& start, bool resuming) {
  System& sys = sim.system();
  const Comm comm = sys.comm;
  const bool root = comm.root();
  RunSummary summary;
  std::unique_ptr<SeriesWriter> series;
  if (opt.write_outputs) {
    summary.out_dir = open_run_folder(comm, opt.out_dir, scene.name, scene.text);
    if (root) series = std::make_unique<SeriesWriter>(summary.out_dir + "/series.csv", series_columns(sys));
  }
  RunDriver driver(sim, summary.out_dir, scene.text);

  std::int64_t total_steps = 0;
  std::vector<std::int64_t> stage_steps;
  for (const auto& st : scene.stages) {
    stage_steps.push_back(std::max<std::int64_t>(1, std::llround(st.stop.duration / sys.dt)));
    total_steps += stage_steps.back();
  }
  for (std::int64_t k = 0; k < start.stage; ++k) total_steps -= stage_steps[static_cast<std::size_t>(k)];
  total_steps -= start.stage_step;
  Progress progress(opt.progress_bar && root);
  sim.watch_stop(opt.stop);
  sim.keep_step_times(opt.step_times);
  std::size_t warned = sim.warnings().size();
  bool packing_warned = false;
  auto warn = [&](const std::string& w) {
    if (root) std::fprintf(stderr, "%s[sable] warning: %s\n", opt.progress_bar ? "\n" : "", w.c_str());
    summary.warnings.push_back(w);
  };
  // One measurement serves every trigger of a step.
  Measurement m;
  std::int64_t measured_step = -1;
  auto measured = [&]() -> const Measurement& {
    if (measured_step != sys.step) {
      sim.sync_ghosts();
      auto t = sim.timer().time(Phase::measure);
      m = measure(sys, sim.neighbors());
      measured_step = sys.step;
      for (; warned < sim.warnings().size(); ++warned) warn(sim.warnings()[warned]);
      if (!packing_warned && sys.dt > m.contacts.packing_step) {
        // Past this bound the packing heats up numerically (tests/sim/hard_cases_test.cpp).
        packing_warned = true;
        char w[400];
        std::snprintf(w, sizeof w,
                      "time step %.4g s above the stable step of the packing, %.4g s, at step %lld (%d contacts on a "
                      "grain; series column packing_step): the stiffest contacts under load need a smaller time_step",
                      sys.dt, m.contacts.packing_step, static_cast<long long>(sys.step), max_contacts(sys));
        warn(w);
      }
    }
    return m;
  };
  // A row of series.csv: measured on every rank (the measurement is collective), written by rank 0.
  auto write_row = [&](std::size_t stage) {
    const auto row = series_row(sys, stage, measured(), sim.halo().stats());
    auto t = sim.timer().time(Phase::output);
    if (series) series->row(row);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t first_step_of_run = sys.step;
  const auto first_stage = static_cast<std::size_t>(start.stage);
  for (std::size_t k = first_stage; k < scene.stages.size(); ++k) {
    const bool resumed_stage = resuming && k == first_stage;
    if (!resumed_stage) {
      apply_stage(scene, k, sim);
      if (k == 0) sim.setup();
    }
    const Stage& st = scene.stages[k];
    const std::string label = "stage " + std::to_string(k + 1) + "/" + std::to_string(scene.stages.size()) + " " + st.name;
    const std::int64_t origin = sys.step - (resumed_stage ? start.stage_step : 0);  // the stage's step 0
    bool met = false;  // a stop condition ended the stage
    // A snapshot at the last step of a stage is the start of the next one.
    driver.set_position([&, k] {
      const std::int64_t s = sys.step - origin;
      if (s < stage_steps[k] && !met) return RunPosition{static_cast<std::int64_t>(k), s, sim.stage_start(), {}};
      return RunPosition{static_cast<std::int64_t>(k + 1), 0, sys.time, {}};
    });
    driver.clear();
    if (opt.write_outputs)
      driver.add({scene.output.series_every, 0, [&] {
                    write_row(k);
                    return false;
                  }});
    if (st.stop.kinetic_energy_below || st.stop.max_speed_below)
      driver.add({st.stop.check_every, origin, [&] {
                    const Measurement& now = measured();
                    const bool ke_ok = !st.stop.kinetic_energy_below || now.energy.kinetic() < *st.stop.kinetic_energy_below;
                    const bool v_ok = !st.stop.max_speed_below || now.max_speed < *st.stop.max_speed_below;
                    met = ke_ok && v_ok;
                    return met;
                  }});
    driver.add({kProgressEvery, 0, [&] {
                  const Measurement& now = measured();
                  char fig[160];
                  std::snprintf(fig, sizeof fig, "t=%.4g s KE=%.3g J Z=%.2f", sys.time, now.energy.kinetic(),
                                now.contacts.coordination());
                  if (root)
                    progress.update(static_cast<double>(sys.step - first_step_of_run) / static_cast<double>(total_steps),
                                    label, fig);
                  return false;
                }});
    if (opt.write_outputs && scene.output.snapshot_every > 0)
      driver.add({scene.output.snapshot_every, 0, [&] {
                    driver.snapshot();
                    return false;
                  }});
    // The stepping loop's own time, as LAMMPS' "Loop time": the steps with their in-run output,
    // not the setup or the snapshot closing a stage.
    const auto loop_start = std::chrono::steady_clock::now();
    const PhaseTimer phases_before = sim.timer();
    const RunEnd end = driver.run(origin + stage_steps[k] - sys.step);
    if (met) total_steps -= origin + stage_steps[k] - sys.step;
    summary.loop_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
    summary.phases += sim.timer().since(phases_before);
    if (end == RunEnd::stopped) {
      summary.stopped = true;
      summary.checkpoint = driver.checkpoint();
      break;
    }
    if (opt.write_outputs) {
      // The end of a stage: the next one starts from here.
      driver.snapshot();
      if (sys.step % scene.output.series_every != 0) write_row(k);  // the stage's last row
    }
  }
  if (root) progress.finish();
  summary.steps = sys.step - first_step_of_run;
  summary.final_step = sys.step;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto grains = comm.sum(static_cast<std::int64_t>(sys.particles.owned()));
  summary.grains = grains;
  summary.phase_spread = phase_spread(comm, summary.phases);
  summary.halo = sim.halo().stats();
  summary.particle_steps_per_second = static_cast<double>(grains) * static_cast<double>(summary.steps) /
                                      (summary.loop_seconds > 0.0 ? summary.loop_seconds : summary.wall_seconds);
  summary.final_state = measured();
  if (opt.step_times && opt.write_outputs) write_step_times(summary.out_dir, comm, sim.step_times());
  return summary;
}

}  // namespace

RunSummary run_scene(Scene&& scene, const RunOptions& opt) {
  check_time_step(scene, opt.allow_unstable_dt);  // it reads the scene's system: before the move
  Simulation sim(std::move(scene.system), scene.skin, Distribution::replicated, scene.parallel);
  return run_from(scene, sim, opt, {}, false);
}

RunSummary run_stages(const Scene& scene, Simulation& sim, const RunOptions& opt) {
  check_time_step(scene, opt.allow_unstable_dt);
  return run_from(scene, sim, opt, {}, false);
}

RunSummary resume_run(Checkpoint&& cp, const std::string& scene_file, const RunOptions& opt) {
  const Comm comm = Comm::world();
  const std::string snapshot_file = cp.path;
  refuse_diagnostic(cp);
  Scene scene = load_scene_text(cp.scene_text, snapshot_file + ":scene");
  if (!scene_file.empty() && read_scene_file(scene_file) != cp.scene_text &&
      load_scene(scene_file).text != cp.scene_text)
    throw InputError("--restart " + snapshot_file + ": the snapshot was run with another scene than " + scene_file +
                     " (compare its 'scene' attribute); give no scene to continue with the snapshot's own");
  if (cp.at.stage >= static_cast<std::int64_t>(scene.stages.size()))
    throw InputError("--restart " + snapshot_file + ": the run it was taken of had finished (stage " +
                     std::to_string(cp.at.stage) + " of " + std::to_string(scene.stages.size()) + "); nothing to continue");
  check_time_step(scene, opt.allow_unstable_dt);
  System sys = std::move(scene.system);
  // The stage's settings first (interactions, wall motions, gravity), then the saved state over them.
  restore_checkpoint(cp, sys);
  const std::vector<WallState> walls = cp.walls;
  Simulation sim(std::move(sys), scene.skin, Distribution::partitioned, scene.parallel);
  apply_stage(scene, static_cast<std::size_t>(cp.at.stage), sim);
  // Inside a stage the walls keep their saved velocities; a stage starting now starts them as
  // apply_stage does (a load-controlled wall from rest).
  if (cp.at.stage_step > 0)
    for (std::size_t k = 0; k < walls.size(); ++k) sim.system().walls[k].velocity = walls[k].velocity;
  sim.set_stage_start(cp.at.stage_start);
  sim.resume(std::move(cp.history));
  if (comm.root())
    std::fprintf(stderr, "[sable] continuing %s from step %lld (stage %lld, %lld steps into it)\n", snapshot_file.c_str(),
                 static_cast<long long>(cp.step), static_cast<long long>(cp.at.stage) + 1,
                 static_cast<long long>(cp.at.stage_step));
  return run_from(scene, sim, opt, cp.at, true);
}

}  // namespace sable
