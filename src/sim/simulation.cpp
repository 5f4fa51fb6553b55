#include "sable/sim/simulation.hpp"

#include "sable/neighbor/colored_traversal.hpp"
#include "sable/sim/forces.hpp"
#include "sable/sim/integrator.hpp"
#include "sable/sim/step_guard.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace sable {

namespace {

// The most any grain, owned or ghost, can have moved in a drift at `speed2`, the largest squared
// speed of the drift over all ranks' owned grains (a ghost is a grain some rank owns): what the
// near list's validity adds up (neighbor/near_list.hpp). Plus the rounding of x + dt v, a few ulps
// of the largest coordinate in the domain. Every rank gets the same value, so the ranks' near lists
// are filtered at the same steps: a rank whose filter (a pass over its whole list) fell on a step
// of its own would have kept the others waiting at the step's next meeting.
double step_travel(const System& sys, double speed2) {
  double extent = 0.0;
  for (int a = 0; a < 3; ++a) extent = std::max({extent, std::abs(sys.domain_lo[a]), std::abs(sys.domain_hi[a])});
  return sys.dt * std::sqrt(speed2) + 8.0 * std::numeric_limits<double>::epsilon() * extent;
}

// The threads of the plain steps' team, or 1 for none. A team's waiting threads spin between
// passes: worth it only when each has a core of its own (waiting_patience) and OpenMP was not
// asked to wait passively (OMP_WAIT_POLICY), as MPI runs that share their cores do.
int team_threads() {
  const int threads = omp_get_max_threads();
  if (threads <= 1 || waiting_patience(threads) != kOwnCorePatience || waits_passively()) return 1;
  return threads;
}

}  // namespace

System keep_share(System sys, Distribution d) {
  sys.deepest_overlap = DeepestOverlap{};  // of forces this simulation has not evaluated yet
  const int n = sys.comm.size();
  if (n == 1 || d == Distribution::partitioned) return sys;
  // Any disjoint split will do: the first rebuild sends every particle to the owner of its cell.
  auto& p = sys.particles;
  std::vector<std::uint32_t> mine;
  const auto r = static_cast<std::size_t>(sys.comm.rank());
  for (std::size_t i = r; i < p.owned(); i += static_cast<std::size_t>(n)) mine.push_back(static_cast<std::uint32_t>(i));
  p.resize(p.owned());
  p.permute(mine);
  p.set_owned(mine.size());
  return sys;
}

Simulation::Simulation(System sys, double skin, Distribution d, ParallelSettings par)
    : sys_(keep_share(std::move(sys), d)),
      nb_(sys_, skin),
      halo_(sys_.comm, nb_.grid(), nb_.range(), par.rebalance_threshold, par.block_edge, par.node_channels),
      // The walls' forces and torques, held for the verdict (DeferredWallSum).
      verdict_(sys_.comm, 2 * sys_.walls.size(), par.node_channels),
      speed_balance_(par.speed_balance),
      initial_history_{HistoryArchive(nb_.pairs().width), HistoryArchive(nb_.walls().width)},
      team_(std::make_unique<ThreadTeam>(waiting_patience(omp_get_max_threads()))),
      team_threads_(par.thread_team ? team_threads() : 1) {}

void Simulation::forces(bool ghosts_in_flight, bool defer_walls, const ThreadTail* tail, bool* tail_ran) {
  WallResultants walls;
  double in_flight_seconds = 0.0;  // the ghosts' update, inside the contacts' scope: exchange
  {
    auto t = timer_.time(Phase::contact_forces);
    if (ghosts_in_flight) {
      auto timed = [&in_flight_seconds](auto&& f) {
        const auto start = std::chrono::steady_clock::now();
        f();
        in_flight_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      const GhostsInFlight in_flight{[this, &timed] {
                                       bool in = false;
                                       timed([&] { in = halo_.ghosts_arrived(); });
                                       return in;
                                     },
                                     [this, &timed] { timed([this] { halo_.finish_ghost_update(sys_.particles); }); }};
      try {
        walls = contact_forces_of_rank(sys_, nb_, PairKernel::automatic, &in_flight, team_.get());
      } catch (...) {
        // The update stays consistent for whoever looks next (a diagnostic snapshot syncs the
        // ghosts): the other ranks sent their part at the step's start, so it arrives.
        halo_.finish_ghost_update(sys_.particles);
        throw;
      }
    } else {
      walls = contact_forces_of_rank(sys_, nb_, PairKernel::automatic, nullptr, team_.get(), tail, tail_ran);  // zeroes the resultants, adds gravity, then pairs and walls
    }
    finish_contact_counts(sys_);
    apply_water_change(sys_);
  }
  timer_.shift(Phase::contact_forces, Phase::exchange, in_flight_seconds);
  if (defer_walls) {
    wall_sum_.hold(sys_, std::move(walls));
    return;
  }
  auto t = timer_.time(Phase::exchange);
  sum_wall_resultants(sys_, std::move(walls));
}

void Simulation::rebuild(HistoryArchives history, bool at_build_positions) {
  {
    auto t = timer_.time(Phase::guard);
    check_containment(sys_);
  }
  {
    auto t = timer_.time(Phase::exchange);
    halo_.drop_ghosts(sys_.particles);
    halo_.migrate(sys_.particles, history);
  }
  {
    auto t = timer_.time(Phase::neighbor);
    nb_.sort_owned(sys_);
  }
  {
    auto t = timer_.time(Phase::exchange);
    halo_.build_ghosts(sys_.particles, nb_.grid());
  }
  auto t = timer_.time(Phase::neighbor);
  nb_.build_lists(sys_, history, at_build_positions);
}

void Simulation::repartition_in_place(std::vector<double> shares) {
  if (!halo_.active()) return;
  halo_.repartition_with_shares(std::move(shares));
  HistoryArchives history;
  {
    auto t = timer_.time(Phase::neighbor);
    history = nb_.archive(sys_);
  }
  resume(std::move(history));
}

void Simulation::balance_by_speed() {
  // A rank's pace: the median of its steps' busy seconds (its own computing, without the waits).
  // Not the mean: a core shared in time slices with another process runs some steps at full
  // speed and stops for milliseconds in others, and ranks that meet every step all stop with it
  // whatever their shares; only a core that computes slower at every step (another tenant on its
  // caches and memory) gains from less work. Both were measured (docs/performance.md, session 20).
  std::vector<double> pace, work;
  const auto steps = static_cast<double>(busy_steps_.size());
  {
    auto t = timer_.time(Phase::exchange);
    double median = 0.0;
    if (!busy_steps_.empty()) {
      const auto mid = busy_steps_.begin() + static_cast<std::ptrdiff_t>(busy_steps_.size() / 2);
      std::nth_element(busy_steps_.begin(), mid, busy_steps_.end());
      median = *mid;
    }
    const auto& p = sys_.particles;
    double mine = 0.0;  // as the partition counts it (Halo::block_work): a grain and its contacts
    for (std::size_t i = 0; i < p.owned(); ++i) mine += 1.0 + p.contact_count[i];
    pace = sys_.comm.all_gather(median);
    work = sys_.comm.all_gather(mine);
  }
  busy_steps_.clear();
  const SpeedVerdict v = judge_speeds(pace, work, sys_.comm.max(steps), speed_balance_.threshold, repartition_cost_);
  if (!v.repartition) return;
  const auto start = std::chrono::steady_clock::now();
  repartition_in_place(v.shares);
  repartition_cost_ = sys_.comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void Simulation::resume(HistoryArchives history) {
  // Grains and walls go where they were at the last rebuild for the binning and the lists, then
  // back to where they are; position_at_build travels with each grain through the migration.
  auto& p = sys_.particles;
  auto swap_positions = [this, &p] {
    for (std::size_t i = 0; i < p.size(); ++i) std::swap(p.position[i], p.position_at_build[i]);
    for (auto& w : sys_.walls) std::swap(w.displacement, w.shift_at_build);
  };
  swap_positions();
  rebuild(std::move(history), true);
  swap_positions();
  ghosts_synced_ = false;
}

void Simulation::setup() {
  // The lists' current history (setup may be called again on a running system) and a restart's.
  HistoryArchives h = nb_.archive(sys_);
  h.pairs.merge(initial_history_.pairs);
  h.walls.merge(initial_history_.walls);
  initial_history_ = HistoryArchives();
  rebuild(std::move(h));
  forces();
  ghosts_synced_ = false;
  busy_steps_.clear();
}

void Simulation::sync_ghosts() {
  if (ghosts_synced_) return;
  auto t = timer_.time(Phase::exchange);
  halo_.update_ghosts(sys_.particles);
  ghosts_synced_ = true;
}

void Simulation::step() { advance(1); }

// The time step, phase after phase (each timed by PhaseTimer):
//   integrate   kick(dt/2) and drift(dt) in one pass; the walls move
//   guard       the pass's per-grain checks and one reduction over the ranks: a rebuild due, a
//               fault, a stop asked for, the fastest grain (neighbor: the rebuild check)
//   neighbor    a rebuild of the lists (with migration and ghosts on several ranks), or
//   exchange    the ghosts' update, started here and finished inside the contact phase
//   contact_forces  gravity, grain pairs, grain–wall contacts, water
//   integrate   the walls' work, the clock, the last kick(dt/2)
// The steps that rebuild nothing run on the thread team (core/thread_team.hpp), and each one's
// last half kick is the next one's first pass (a grain gets both half kicks with the same forces,
// in registers: the same bits). A step that must rebuild leaves the team after its verdict and
// finishes outside it, where the rebuild's threaded loops open their own regions.
std::int64_t Simulation::advance(std::int64_t count) {
  StepLoop loop;
  loop.count = count;
  loop.defer_walls = DeferredWallSum::allowed(sys_);
  loop.ended = count <= 0;
  while (!loop.ended) {
    team_->run(team_threads_, [&] {
      while (!loop.ended && !speed_balance_due() && !run_step(loop, true)) {
      }
    });
    if (!loop.ended) run_step(loop, false);
  }
  return loop.done;
}

bool Simulation::run_step(StepLoop& loop, bool on_team) {
  if (!loop.rebuild_pending) {
    loop.before = timer_;
    if (speed_balance_due()) balance_by_speed();
    const DriftPass drift = kick_drift_phase(loop.pending);
    loop.rebuild_pending = verdict_phase(drift);
    if (loop.rebuild_pending && on_team) return true;  // rebuilt off the team (advance)
  }
  const bool rebuild_now = std::exchange(loop.rebuild_pending, false);
  const bool in_flight = !rebuild_now && halo_.active();
  if (rebuild_now) {
    HistoryArchives history;
    {
      auto t = timer_.time(Phase::neighbor);
      history = nb_.archive(sys_);
    }
    rebuild(std::move(history));
  } else if (in_flight) {
    // The ghosts' update travels while the forces of the blocks that need no ghost are computed.
    auto t = timer_.time(Phase::exchange);
    halo_.start_ghost_update(sys_.particles, Carry::ghost_update(ghost_fields(sys_)));
  }
  nb_.near().moved(step_travel_);
  const bool next_follows = loop.done + 1 < loop.count && !stop_requested_;
  contact_phase(in_flight, loop.defer_walls, on_team && next_follows);
  finish_step(loop);
  return false;
}

bool Simulation::speed_balance_due() const {
  const std::int64_t every = speed_balance_.every;
  return halo_.active() && every > 0 && sys_.step > 0 && sys_.step % every == 0;
}

DriftPass Simulation::kick_drift_phase(double pending) {
  const double dt = sys_.dt;
  auto t = timer_.time(Phase::integrate);
  DriftPass drift;
  if (drift_ready_) {
    // The grains' part ran in the last step's traversal, each thread on its share once its forces
    // were final (contact_phase): the walls' part is left.
    drift = ready_drift_;
    drift_ready_ = false;
    kick_drift_walls(sys_, 0.5 * dt, dt, stage_time());
  } else {
    const TraversalPlan& plan = nb_.plan();
    const std::span<const std::uint32_t> shares = plan.split ? std::span<const std::uint32_t>(plan.share_edge)
                                                             : std::span<const std::uint32_t>{};
    drift = kick_drift(sys_, pending, 0.5 * dt, dt, stage_time(), GrainScan::travel2(sys_.guard, dt), shares,
                       team_.get());
  }
  // The first half of the walls' work, with the last step's resultants: now if they are known,
  // after the verdict that sums them if they are held.
  if (!wall_sum_.pending()) add_wall_half_step_work(sys_, dt);
  return drift;
}

bool Simulation::verdict_phase(const DriftPass& drift) {
  const double dt = sys_.dt;
  enum : unsigned { kRebuildDue = 1, kFault = 2, kStop = 4, kDeepOverlap = 8 };
  unsigned flags = 0;
  {
    auto t = timer_.time(Phase::neighbor);
    if (nb_.rebuild_due(sys_, drift.drift2)) flags |= kRebuildDue;
  }
  double speed2 = 0.0;           // over all ranks
  double verdict_seconds = 0.0;  // the reduction: the step's meeting of the ranks, timed as exchange
  {
    // The deepest overlap is that of the last force evaluation.
    auto t = timer_.time(Phase::guard);
    const StepScan scan = step_scan_result(sys_, sys_.guard, drift.scan);
    if (scan.fault) flags |= kFault;
    if (stop_flag_ && *stop_flag_ != 0) flags |= kStop;
    if (!overlap_warned_ && sys_.deepest_overlap.ratio > sys_.guard.overlap_warning) flags |= kDeepOverlap;
    const bool walls_held = wall_sum_.pending();
    const auto start = std::chrono::steady_clock::now();
    const Comm::BitsAndMax verdict = verdict_.any_bits_and_max(flags, drift.speed2, wall_sum_.sums());
    verdict_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    flags = verdict.bits;
    speed2 = verdict.max;
    if (walls_held) {
      // The last step's second half of the work, then this step's first: the order of a step
      // that summed them at once.
      wall_sum_.apply(sys_, dt);
      add_wall_half_step_work(sys_, dt);
    }
    if (flags & kFault) raise_if_any(sys_.comm, scan.fault);
    if (flags & kDeepOverlap) {
      warnings_.push_back(deep_overlap_warning(sys_));
      overlap_warned_ = true;
    }
  }
  timer_.shift(Phase::guard, Phase::exchange, verdict_seconds);
  stop_requested_ = (flags & kStop) != 0;
  step_travel_ = step_travel(sys_, speed2);
  return (flags & kRebuildDue) != 0;
}

void Simulation::contact_phase(bool in_flight, bool defer_walls, bool fuse_next_drift) {
  if (!fuse_next_drift || !team_->running() || halo_.active()) {
    forces(in_flight, defer_walls);
    return;
  }
  // The next step's kick and drift (with the half kick this step leaves to it) inside this
  // step's traversal: each thread moves the grains only its blocks write as soon as it has
  // finished its colors, then the rest once all have (ThreadTail). One meeting a step fewer.
  const double dt = sys_.dt, h = 0.5 * dt, travel2 = GrainScan::travel2(sys_.guard, dt);
  std::vector<DriftSlot> slots(static_cast<std::size_t>(omp_get_max_threads()));
  ParticleStore& p = sys_.particles;
  const ThreadTail tail = [&](std::uint32_t first, std::uint32_t last, std::span<const std::uint8_t> flags, bool shared) {
    slots[static_cast<std::size_t>(omp_get_thread_num())].seen.merge(
        kick_drift_share(p, h, h, dt, travel2, first, last, flags, shared));
  };
  bool ran = false;
  forces(in_flight, defer_walls, &tail, &ran);
  if (ran) {
    ready_drift_ = merged(slots);
    drift_ready_ = true;
  }
}

void Simulation::finish_step(StepLoop& loop) {
  const double h = 0.5 * sys_.dt;
  if (!loop.defer_walls) {
    auto t = timer_.time(Phase::integrate);
    add_wall_half_step_work(sys_, sys_.dt);
  }
  sys_.time += sys_.dt;
  ++sys_.step;
  ghosts_synced_ = false;
  ++loop.done;
  loop.ended = loop.done == loop.count || stop_requested_;
  if (loop.ended) {
    // Whoever looks next sees the walls as a step without deferral leaves them.
    auto t = timer_.time(Phase::exchange);
    wall_sum_.settle(sys_, sys_.dt);
  }
  {
    // No half-kicked state leaves advance: its last step ends with its own kick.
    auto t = timer_.time(Phase::integrate);
    if (loop.ended) {
      kick(sys_, h, team_.get());
    } else {
      kick_walls(sys_, h);
    }
  }
  loop.pending = loop.ended ? 0.0 : h;
  const PhaseTimer spent = timer_.since(loop.before);
  if (keep_step_times_) step_times_.push_back(spent);
  if (speed_balance_.every > 0 && halo_.active())
    busy_steps_.push_back(spent.seconds(Phase::contact_forces) + spent.seconds(Phase::integrate));
}

}  // namespace sable
