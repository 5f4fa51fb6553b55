#include "sable/app/runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "sable/app/progress.hpp"
#include "sable/io/output_dir.hpp"
#include "sable/io/series_writer.hpp"
#include "sable/io/snapshot.hpp"
#include "sable/sim/time_step.hpp"

namespace sable {

void check_time_step(const Scene& scene, bool allow_unstable) {
  const TimeStepReport r = time_step_report(scene.system);
  if (scene.system.dt > r.stable_limit && !allow_unstable) {
    std::ostringstream m;
    m.precision(4);
    m << scene.file << ": key 'time_step': " << scene.system.dt << " s is above the stable limit " << r.stable_limit
      << " s (Rayleigh " << r.rayleigh << " s, oscillation limit 2/w0 " << r.oscillation
      << " s); lower it, or pass --allow-unstable-dt to run anyway";
    throw InputError(m.str());
  }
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

std::vector<Column> series_columns(const System& sys) {
  std::vector<Column> c = {
      {"step", "-"}, {"time", "s"}, {"stage", "-"},
      {"kinetic_energy", "J"}, {"rotational_energy", "J"}, {"elastic_energy", "J"}, {"gravity_potential", "J"},
      {"dissipated_damping", "J"}, {"dissipated_friction", "J"}, {"work_cohesion", "J"}, {"work_walls", "J"},
      {"energy_balance", "J"}, {"contacts", "-"}, {"wall_contacts", "-"}, {"cohesive_pairs", "-"},
      {"coordination", "-"}, {"mean_normal_force", "N"}, {"max_cohesion_force", "N"}, {"max_overlap_ratio", "-"},
      {"max_speed", "m/s"}};
  for (const auto& w : sys.walls) {
    for (const char* a : {"x", "y", "z"}) c.push_back({w.name + "_force_" + a, "N"});
    for (const char* a : {"x", "y", "z"}) c.push_back({w.name + "_displacement_" + a, "m"});
  }
  return c;
}

std::vector<double> series_row(const System& sys, std::size_t stage, const Measurement& m) {
  const auto& e = m.energy;
  const auto& c = m.contacts;
  std::vector<double> r = {static_cast<double>(sys.step), sys.time, static_cast<double>(stage),
                           e.kinetic_translational, e.kinetic_rotational, e.elastic, e.gravity_potential,
                           e.dissipated_damping, e.dissipated_friction, e.work_cohesion, e.work_walls, e.balance(),
                           static_cast<double>(c.pair_contacts), static_cast<double>(c.wall_contacts),
                           static_cast<double>(c.cohesive_pairs), c.coordination(), c.mean_normal_force,
                           c.max_cohesion_force, c.max_overlap_ratio, m.max_speed};
  for (const auto& w : sys.walls) {
    for (int a = 0; a < 3; ++a) r.push_back(w.force[a]);
    for (int a = 0; a < 3; ++a) r.push_back(w.displacement[a]);
  }
  return r;
}

}  // namespace

RunSummary run_scene(const Scene& scene, const RunOptions& opt) {
  Simulation sim(scene.system, scene.skin);
  return run_stages(scene, sim, opt);
}

RunSummary run_stages(const Scene& scene, Simulation& sim, const RunOptions& opt) {
  check_time_step(scene, opt.allow_unstable_dt);
  RunSummary summary;
  std::unique_ptr<SeriesWriter> series;
  if (opt.write_outputs) {
    summary.out_dir = prepare_output_dir(opt.out_dir, scene.name);
    std::filesystem::create_directories(summary.out_dir + "/snapshots");
    write_file_atomically(summary.out_dir + "/scene.yaml", scene.text);
    std::fprintf(stderr, "[sable] results go to %s\n", summary.out_dir.c_str());
  }
  System& sys = sim.system();
  if (opt.write_outputs) series = std::make_unique<SeriesWriter>(summary.out_dir + "/series.csv", series_columns(sys));

  std::int64_t total_steps = 0;
  std::vector<std::int64_t> stage_steps;
  for (const auto& st : scene.stages) {
    stage_steps.push_back(std::max<std::int64_t>(1, std::llround(st.stop.duration / sys.dt)));
    total_steps += stage_steps.back();
  }
  Progress progress(opt.progress_bar);
  const auto t0 = std::chrono::steady_clock::now();
  apply_stage(scene, 0, sim);
  sim.setup();
  std::int64_t done = 0;
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    if (k > 0) apply_stage(scene, k, sim);
    const Stage& st = scene.stages[k];
    const std::string label = "stage " + std::to_string(k + 1) + "/" + std::to_string(scene.stages.size()) + " " + st.name;
    for (std::int64_t s = 0; s < stage_steps[k]; ++s) {
      sim.step();
      ++done;
      const bool series_due = series && sys.step % scene.output.series_every == 0;
      const bool check_due = (st.stop.kinetic_energy_below || st.stop.max_speed_below) && (s + 1) % st.stop.check_every == 0;
      const bool progress_due = sys.step % 200 == 0;
      if (series_due || check_due || progress_due) {
        Measurement m;
        {
          auto t = sim.timer().time(Phase::measure);
          m = measure(sys, sim.neighbors());
        }
        if (!std::isfinite(m.energy.kinetic()))
          throw RunError("non-finite kinetic energy at step " + std::to_string(sys.step) + " (time " +
                         std::to_string(sys.time) + " s): the run diverged; lower the time step");
        if (series_due) {
          auto t = sim.timer().time(Phase::output);
          series->row(series_row(sys, k, m));
        }
        char fig[160];
        std::snprintf(fig, sizeof fig, "t=%.4g s KE=%.3g J Z=%.2f", sys.time, m.energy.kinetic(), m.contacts.coordination());
        progress.update(static_cast<double>(done) / static_cast<double>(total_steps), label, fig);
        if (check_due) {
          const bool ke_ok = !st.stop.kinetic_energy_below || m.energy.kinetic() < *st.stop.kinetic_energy_below;
          const bool v_ok = !st.stop.max_speed_below || m.max_speed < *st.stop.max_speed_below;
          if (ke_ok && v_ok) {
            total_steps -= stage_steps[k] - (s + 1);
            break;
          }
        }
      }
      if (opt.write_outputs && scene.output.snapshot_every > 0 && sys.step % scene.output.snapshot_every == 0) {
        auto t = sim.timer().time(Phase::output);
        write_snapshot(snapshot_path(summary.out_dir, sys.step), sys, sim.neighbors(), scene.text);
      }
    }
    if (opt.write_outputs) {
      auto t = sim.timer().time(Phase::output);
      write_snapshot(snapshot_path(summary.out_dir, sys.step), sys, sim.neighbors(), scene.text);
      if (series && sys.step % scene.output.series_every != 0) series->row(series_row(sys, k, measure(sys, sim.neighbors())));
    }
  }
  progress.finish();
  summary.steps = done;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.particle_steps_per_second =
      static_cast<double>(sys.particles.owned()) * static_cast<double>(done) / summary.wall_seconds;
  summary.final_state = measure(sys, sim.neighbors());
  return summary;
}

}  // namespace sable
