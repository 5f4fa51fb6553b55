// sable: the command line. `sable run SCENE`, `sable check SCENE`, --help, --version.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "sable/app/runner.hpp"
#include "sable/app/stop_signals.hpp"
#include "sable/io/snapshot_compare.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/parallel/mpi_comm.hpp"
#include "sable/core/error.hpp"
#include "sable/scene/scene.hpp"
#include "sable/shear/direct_shear.hpp"
#include "sable/sim/phase_timer.hpp"
#include "sable/sim/time_step.hpp"


#if defined(__SANITIZE_ADDRESS__)
// Open MPI keeps allocations until the process ends; LeakSanitizer would fail every exit on them
// (the CI runs ASan with detect_leaks=0 for the same reason).
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

namespace {

int check_command(const sable::Scene& scene) {
  const auto& sys = scene.system;
  const auto r = sable::time_step_report(sys);
  if (!sable::Comm::world().root()) return sys.dt <= r.stable_limit ? 0 : 3;  // one report under mpirun
  std::printf("scene            %s (%s)\n", scene.name.c_str(), scene.file.c_str());
  std::printf("grains           %zu, walls %zu, materials %zu\n", sys.particles.size(), sys.walls.size(),
              sys.materials.size());
  std::printf("laws             normal=%s tangential=%s cohesion=%s\n", sys.law_names.normal.c_str(),
              sys.law_names.tangential.c_str(), sys.law_names.cohesion.c_str());
  const std::uint64_t grain_bytes = sable::least_bytes_per_grain(sys);
  std::printf("memory           at least %.3g MiB a rank (%llu bytes a grain)\n",
              static_cast<double>(sys.particles.size()) * static_cast<double>(grain_bytes) / (1 << 20),
              static_cast<unsigned long long>(grain_bytes));
  std::printf("time step        %.4g s\n", sys.dt);
  std::printf("Rayleigh step    %.4g s  (dt = %.3g of it)\n", r.rayleigh, sys.dt / r.rayleigh);
  std::printf("2 sqrt(m*/k)     %.4g s  (oscillation limit of the stiffest contact, damped)\n", r.oscillation);
  std::printf("stable limit     %.4g s  -> %s\n", r.stable_limit, sys.dt <= r.stable_limit ? "ok" : "TOO LARGE");
  std::printf("contact duration %.4g s  (impact speed %.3g m/s), %.1f steps per contact\n", r.contact_duration,
              r.reference_speed, r.steps_per_contact);
  for (const auto& n : r.notes) std::printf("note             %s\n", n.c_str());
  if (sys.dt <= r.stable_limit) return 0;
  // What `sable run` answers, word for word; it runs such a scene only with --allow-unstable-dt.
  try {
    sable::check_stable_step(sys, sys.dt, scene.file, "time_step", "--allow-unstable-dt");
  } catch (const sable::InputError& e) {
    std::fprintf(stderr, "sable: error: %s\n", e.what());
  }
  return 3;
}

// A failure during a run may be one rank's alone: report it with the rank, and on several ranks
// end the whole job (the others could be waiting in a collective call forever).
int fail(int code, const char* what, const char* message) {
  const sable::Comm world = sable::Comm::world();
  if (world.size() == 1) {
    std::fprintf(stderr, "sable: %s: %s\n", what, message);
    return code;
  }
  std::fprintf(stderr, "sable: %s (rank %d of %d): %s\n", what, world.rank(), world.size(), message);
  std::fflush(stderr);
  MPI_Abort(mpi_comm(world), code);
  return code;
}

// A run stopped by a signal: where to continue from, and the shell's code for the signal.
int stopped(const sable::StopSignals& signals, const std::string& checkpoint, long long step) {
  const int sig = signals.received() != 0 ? signals.received() : SIGTERM;
  if (sable::Comm::world().root()) {
    if (step > 0) std::fprintf(stderr, "sable: stopped by signal %d after step %lld\n", sig, step);
    else std::fprintf(stderr, "sable: stopped by signal %d\n", sig);
    if (!checkpoint.empty()) std::fprintf(stderr, "sable: continue with: sable run --restart %s\n", checkpoint.c_str());
  }
  return 128 + sig;
}

// Each named phase's share of a loop's time on rank 0 and, over several ranks, each phase's
// least, mean and most seconds (a most well above the mean: the others waited at the next meeting,
// which the exchange phase holds).
void print_phase_shares(const char* loop, double seconds, const sable::PhaseTimer& phases, const sable::PhaseSpread& spread) {
  if (seconds <= 0.0) return;
  auto name = [](int k) { return std::string(sable::kPhaseNames[static_cast<std::size_t>(k)]); };
  std::printf("%s on rank 0:", loop);
  for (int k = 0; k < static_cast<int>(sable::Phase::count); ++k)
    std::printf("%s %s %.1f%%", k == 0 ? "" : ",", name(k).c_str(), 100.0 * phases.seconds(static_cast<sable::Phase>(k)) / seconds);
  std::printf("\n");
  if (spread.ranks < 2) return;
  std::printf("%s over %d ranks, least/mean/most s:", loop, spread.ranks);
  for (int k = 0; k < static_cast<int>(sable::Phase::count); ++k) {
    const auto p = static_cast<sable::Phase>(k);
    std::printf("%s %s %.3g/%.3g/%.3g", k == 0 ? "" : ",", name(k).c_str(), spread.least.seconds(p), spread.mean.seconds(p),
                spread.most.seconds(p));
  }
  std::printf("\n");
}

// The throughput over the stepping loop (as LAMMPS' "Loop time": no setup, no closing snapshot)
// and each phase's share of it on rank 0, as LAMMPS' timing breakdown.
void print_done(const sable::RunSummary& s, const char* more) {
  std::printf("done: %lld %ssteps in %.2f s (stepping loop %.2f s), %.3g particle-steps/s, %lld grains\n",
              static_cast<long long>(s.steps), more, s.wall_seconds, s.loop_seconds, s.particle_steps_per_second,
              static_cast<long long>(s.grains));
  print_phase_shares("stepping loop", s.loop_seconds, s.phases, s.phase_spread);
  if (s.phase_spread.ranks < 2) return;
  std::printf("ranks: %d, repartitions %lld (%lld by the ranks' speeds), work imbalance %.3f, ghosts %.3f a grain "
              "(%.2f of them updated in place, %.2f through shared memory)\n",
              s.phase_spread.ranks, static_cast<long long>(s.halo.repartitions),
              static_cast<long long>(s.halo.speed_repartitions), s.halo.imbalance, s.halo.ghost_fraction,
              s.halo.in_place_fraction, s.halo.channel_fraction);
}

void print_direct_shear(const sable::DirectShearSummary& s, bool resumed) {
  if (!sable::Comm::world().root()) return;
  std::printf("done: %lld shear steps, %.1f s in all; solid fraction %.4f (preparation friction %.4f)\n",
              static_cast<long long>(s.steps), s.wall_seconds, s.solid_fraction, s.preparation_friction);
  std::printf("peak shear stress %.2f kPa, residual %.2f kPa, final height change %+.4f mm\n", 1e-3 * s.peak_shear_stress,
              1e-3 * s.residual_shear_stress, 1e3 * s.final_height_change);
  std::printf("shear stepping loop: %.2f s\n", s.shear_loop_seconds);
  print_phase_shares("shear stepping loop", s.shear_loop_seconds, s.shear_phases, s.shear_phase_spread);
  std::printf("results: %s (series.csv%s, snapshots/, snapshots.xdmf, scene.yaml, summary.json)\n", s.out_dir.c_str(),
              resumed ? " from the restart on" : ", preparation.csv");
}

void print_warnings(const std::vector<std::string>& warnings) {
  if (!sable::Comm::world().root() || warnings.empty()) return;
  std::printf("warnings: %zu (see above)\n", warnings.size());
}

}  // namespace

int main(int argc, char** argv) {
  sable::MpiSession mpi(&argc, &argv);
  CLI::App app{"sable: discrete element simulation of granular materials"};
  app.set_version_flag("--version", std::string("sable ") + SABLE_VERSION);
  app.require_subcommand(1);

  std::string scene_file, out_dir, restart;
  std::vector<std::string> sets;
  bool allow_unstable = false, no_progress = false, step_times = false;
  auto* run = app.add_subcommand("run", "run a scene file");
  run->add_option("scene", scene_file, "scene file (YAML); with --restart optional (the snapshot holds its scene)");
  run->add_option("--restart", restart, "continue the run a snapshot (results/<run>/snapshots/step_*.h5) was taken of");
  run->add_option("--set", sets, "override a key of the scene: key.path=value (repeatable)");
  run->add_option("--out", out_dir, "results folder (must be new or empty; default results/<name>[-N])");
  run->add_flag("--allow-unstable-dt", allow_unstable, "run even if the time step exceeds the stable limit");
  run->add_flag("--no-progress", no_progress, "plain log lines instead of a progress bar");
  run->add_flag("--step-times", step_times,
                "write each step's seconds in each phase, one file per rank: <out>/step_times.rank<R>.csv (load balance, host noise)");

  auto* check = app.add_subcommand("check", "report the time-step criteria of a scene without running it");
  check->add_option("scene", scene_file, "scene file (YAML)")->required();
  check->add_option("--set", sets, "override a key of the scene: key.path=value (repeatable)");

  std::vector<std::string> compared;
  auto* compare = app.add_subcommand("compare", "compare two snapshots grain by grain; exit 0 if every saved field has the same bits");
  compare->add_option("snapshots", compared, "two snapshot files (HDF5)")->required()->expected(2);

  // A first word that is no command is named (CLI11 would say only that a command is missing).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    if (word != "run" && word != "check" && word != "compare") {
      if (sable::Comm::world().root())
        std::fprintf(stderr, "sable: error: unknown command '%.80s' (commands: run, check, compare; see --help)\n",
                     word.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors exit 2, as every refused input does; --help and --version exit 0.
    return app.exit(e) == 0 ? 0 : 2;
  }
  const sable::StopSignals signals;
  // The options of a run from the flags (the caller arms the signals just before it runs).
  auto run_options = [&] {
    sable::RunOptions opt;
    opt.out_dir = out_dir;
    opt.allow_unstable_dt = allow_unstable;
    opt.progress_bar = !no_progress && isatty(STDERR_FILENO);
    opt.stop = signals.flag();
    opt.step_times = step_times;
    return opt;
  };
  auto shear_options = [&] {
    if (allow_unstable) throw sable::InputError("--allow-unstable-dt is not available for direct_shear scenes");
    if (step_times) throw sable::InputError("--step-times is not available for direct_shear scenes");
    sable::DirectShearOptions opt;
    opt.out_dir = out_dir;
    opt.progress_bar = !no_progress && isatty(STDERR_FILENO);
    opt.stop = signals.flag();
    return opt;
  };
  try {
    if (compare->parsed()) {
      const auto c = sable::compare_snapshots(compared[0], compared[1]);
      if (!c.same_grains) {
        std::printf("different grains: the snapshots do not hold the same ids\n");
        return 1;
      }
      for (const auto& d : c.differences)
        std::printf("%-20s %zu of %zu grains differ, largest difference %.3g\n", d.field.c_str(), d.grains_differing,
                    c.grains, d.largest);
      if (c.identical()) std::printf("identical: %zu grains, every saved field bit for bit\n", c.grains);
      return c.identical() ? 0 : 1;
    }
    if (run->parsed() && !restart.empty()) {
      if (!sets.empty()) throw sable::InputError("--set cannot change a run being continued from a snapshot");
      sable::Checkpoint cp = sable::read_checkpoint(restart, sable::Comm::world());
      if (sable::is_direct_shear_checkpoint(cp)) {
        const sable::DirectShearOptions opt = shear_options();
        signals.arm();
        const auto s = sable::resume_direct_shear(std::move(cp), scene_file, opt);
        if (s.stopped) return stopped(signals, s.last_snapshot, 0);
        print_direct_shear(s, true);
        return 0;
      }
      const sable::RunOptions opt = run_options();
      signals.arm();
      const auto s = sable::resume_run(std::move(cp), scene_file, opt);
      print_warnings(s.warnings);
      if (s.stopped) return stopped(signals, s.checkpoint, s.final_step);
      if (sable::Comm::world().root()) {
        print_done(s, "more ");
        std::printf("results: %s (series.csv from the restart on, snapshots/, scene.yaml)\n", s.out_dir.c_str());
      }
      return 0;
    }
    if (scene_file.empty()) throw sable::InputError("run: give a scene file (or --restart SNAPSHOT)");
    if (sable::scene_has_key(scene_file, "direct_shear")) {
      const sable::DirectShearScene ds = sable::load_direct_shear(scene_file, sets);
      if (check->parsed()) {
        sable::check_direct_shear_steps(ds);  // what run refuses before the preparation
        return check_command(ds.scene);
      }
      const sable::DirectShearOptions opt = shear_options();
      signals.arm();
      const auto s = sable::run_direct_shear(ds, opt);
      if (s.stopped) {
        if (s.last_snapshot.empty() && sable::Comm::world().root())
          std::fprintf(stderr, "sable: stopped in the preparation; run the scene again (it prepares the same sample, "
                               "or reads it from its cache once saved)\n");
        return stopped(signals, s.last_snapshot, 0);
      }
      print_direct_shear(s, false);
      return 0;
    }
    sable::Scene scene = sable::load_scene(scene_file, sets);
    if (check->parsed()) return check_command(scene);
    const sable::RunOptions opt = run_options();
    signals.arm();
    const auto s = sable::run_scene(std::move(scene), opt);
    print_warnings(s.warnings);
    if (s.stopped) return stopped(signals, s.checkpoint, s.final_step);
    if (sable::Comm::world().root()) {
      print_done(s, "");
      std::printf("results: %s (series.csv, snapshots/, scene.yaml, snapshots.xdmf)\n", s.out_dir.c_str());
    }
    return 0;
  } catch (const sable::InputError& e) {
    // Input is read the same way on every rank: one report is enough.
    if (sable::Comm::world().root()) std::fprintf(stderr, "sable: error: %s\n", e.what());
    return 2;
  } catch (const sable::StepFailure& e) {
    // Raised on every rank together with the same report.
    if (sable::Comm::world().root()) std::fprintf(stderr, "sable: run failed: %s\n", e.what());
    return 4;
  } catch (const sable::RunError& e) {
    return fail(4, "run failed", e.what());
  } catch (const std::exception& e) {
    return fail(5, "unexpected error", e.what());
  }
}
