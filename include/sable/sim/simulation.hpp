// Time stepping as an explicit sequence of named, timed phases:
//   kick(dt/2) and drift(dt), one pass that also runs the guard's per-grain checks → guard (one
//   reduction: rebuild due? a fault? a stop asked for?)
//   → [rebuild if due: containment check, migrate, ghosts, lists | else: ghost update started]
//   → forces (gravity, pairs, walls, water; the blocks that need no ghost first, then the ghost
//   update finished, then the others) → the wall resultants summed over the ranks → kick(dt/2),
//   which advance() leaves to the next step's first pass when nobody looks at the grains in between
// On several ranks (System::comm) each rank steps its own particles; the halo keeps the ghosts.
#pragma once

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sable/core/thread_team.hpp"
#include "sable/parallel/halo.hpp"
#include "sable/parallel/node_verdict.hpp"
#include "sable/sim/deferred_wall_sum.hpp"
#include "sable/sim/integrator.hpp"
#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/parallel_settings.hpp"
#include "sable/sim/phase_timer.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// How the particles of the System given to a Simulation are spread over the ranks.
enum class Distribution {
  replicated,   // every rank passes the same full set (a scene loaded on every rank)
  partitioned,  // every rank passes its own disjoint part (a restart read in slices)
};

class Simulation {
 public:
  Simulation(System sys, double skin, Distribution d = Distribution::replicated, ParallelSettings par = {});

  // Builds the lists and the forces of the initial state; called once before the first step.
  void setup();
  // One step; throws StepFailure on every rank (state left as after the drift) if the guard finds
  // a fault (sim/step_guard.hpp).
  void step();
  // Up to `count` steps, as many step() calls give them (the same bits), for a caller that looks
  // at nothing between them: the last half kick of each step is done by the next one's first pass
  // over the grains. Stops early after a step that saw the stop flag; returns the steps done.
  std::int64_t advance(std::int64_t count);
  // A flag (set by a signal handler) asking the run to stop; read every step and agreed over the
  // ranks, so that all stop after the same step.
  void watch_stop(const volatile std::sig_atomic_t* flag) { stop_flag_ = flag; }
  // Whether the last step saw the flag set on any rank.
  bool stop_requested() const { return stop_requested_; }
  // Warnings of the run so far (the first overlap past guard.overlap_warning); same on every rank.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Resets the clock of prescribed wall motions (a new stage starts).
  void start_stage() { stage_start_ = sys_.time; }
  double stage_time() const { return sys_.time - stage_start_; }
  double stage_start() const { return stage_start_; }
  void set_stage_start(double t) { stage_start_ = t; }

  System& system() { return sys_; }
  const System& system() const { return sys_; }
  NeighborSearch& neighbors() { return nb_; }
  const NeighborSearch& neighbors() const { return nb_; }
  const Halo& halo() const { return halo_; }
  PhaseTimer& timer() { return timer_; }
  const PhaseTimer& timer() const { return timer_; }
  // Each step's phase times from now on (on), kept on this rank: the load balance between ranks
  // and the host's noise step by step (sable run --step-times, bench/step_noise.py).
  void keep_step_times(bool on) { keep_step_times_ = on; }
  const std::vector<PhaseTimer>& step_times() const { return step_times_; }

  // Repartitions now, rank r getting the fraction shares[r] of the work, and rebuilds the lists
  // where the grains were at the last rebuild (as resume does): the same bits as without it, on
  // any number of ranks. What the speed balance does (collective; nothing on one rank).
  void repartition_in_place(std::vector<double> shares);

  // Brings the ghosts up to date with their owners' state at the end of the step (velocities
  // after the last kick, contact counts, water). Call before probing contacts (measurements,
  // snapshots); the step itself does not need it. Free on one rank and when already done.
  void sync_ghosts();

  // History to restore at setup (a restart); must be given before setup().
  void set_initial_history(HistoryArchives h) { initial_history_ = std::move(h); }
  // Instead of setup(), for a system restored from a snapshot: rebuilds the lists exactly as they
  // were at the last rebuild before the snapshot (binning the grains and walls where they were
  // then) and keeps the saved forces, so that the run continues with the same bits.
  void resume(HistoryArchives history);

 private:
  // What advance() carries from step to step.
  struct StepLoop {
    std::int64_t count = 0;     // steps asked for
    bool defer_walls = false;   // the walls' resultants are summed in the next step's verdict (DeferredWallSum)
    std::int64_t done = 0;
    bool ended = false;
    double pending = 0.0;       // the grains' half kick the last step left to the next one's first pass
    bool rebuild_pending = false;  // the step drifted and was judged on the team; its rebuild is next
    PhaseTimer before;          // the timer at the step's start
  };
  // One step's phases (advance's comment lists them); on the team, a step whose verdict asks for
  // a rebuild returns true there and is finished by the next call, off the team.
  bool run_step(StepLoop& loop, bool on_team);
  // integrate: the kick–drift pass (with the half kick `pending` the last step left), the walls.
  DriftPass kick_drift_phase(double pending);
  // neighbor and guard: the rebuild check, the per-grain checks and the verdict over the ranks;
  // true if the lists are rebuilt. Throws StepFailure on every rank for a fault.
  bool verdict_phase(const DriftPass& drift);
  // contact_forces; fuse_next_drift: the next step's kick–drift runs inside the traversal
  // (ThreadTail), where one rank's threads are on the team.
  void contact_phase(bool in_flight, bool defer_walls, bool fuse_next_drift);
  // The walls' work, the clock, the last half kick (or the walls' only, the grains' left to the
  // next pass), the step's times.
  void finish_step(StepLoop& loop);
  // Whether this step starts with a repartition of the ranks by speed (balance_by_speed).
  bool speed_balance_due() const;
  // ghosts_in_flight: the ghosts' update was started (Halo::start_ghost_update) and the forces
  // finish it, computing what needs no ghost while it travels. defer_walls: the walls'
  // resultants are held for the next verdict instead of summed over the ranks now.
  void forces(bool ghosts_in_flight = false, bool defer_walls = false, const ThreadTail* tail = nullptr,
              bool* tail_ran = nullptr);
  void rebuild(HistoryArchives history, bool at_build_positions = false);
  // Every speed_balance.every steps: the ranks' paces (median busy seconds a step) and work since
  // the last look, and a repartition by their speeds if judge_speeds says so.
  void balance_by_speed();

  System sys_;
  NeighborSearch nb_;
  Halo halo_;
  NodeVerdict verdict_;  // the step's verdict over the ranks (through the node's memory if they share one)
  SpeedBalanceSettings speed_balance_;
  PhaseTimer timer_;
  DeferredWallSum wall_sum_;
  std::vector<double> busy_steps_;  // each step's busy seconds since the last look at the speeds
  double repartition_cost_ = 0.0;  // seconds the last repartition by speed took (the slowest rank's)
  double stage_start_ = 0.0;
  bool ghosts_synced_ = false;
  HistoryArchives initial_history_;
  const volatile std::sig_atomic_t* stop_flag_ = nullptr;
  bool stop_requested_ = false;
  std::vector<std::string> warnings_;
  bool overlap_warned_ = false;
  bool keep_step_times_ = false;
  std::vector<PhaseTimer> step_times_;
  // The threads of the plain steps (core/thread_team.hpp); held by pointer: a team does not move.
  std::unique_ptr<ThreadTeam> team_;
  int team_threads_ = 1;      // 1: no team (team_threads in simulation.cpp)
  double step_travel_ = 0.0;  // the step's travel bound for the near list (verdict to contacts)
  bool drift_ready_ = false;  // the next step's grains' kick and drift ran in this step's traversal
  DriftPass ready_drift_;     // what that pass saw, for the next kick_drift_phase
};

// Keeps this rank's share of a replicated particle set (every size()-th particle from rank()).
System keep_share(System sys, Distribution d);

}  // namespace sable
