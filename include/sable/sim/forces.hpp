// The force phase: zero the resultants, add gravity, then over colored blocks of cells each block's
// grain–grain contacts and its grains' wall contacts. Every contribution to a grain is added in an
// order that depends only on the state, and wall resultants are exact sums over threads and ranks:
// results are bit-identical for any thread and rank count.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "sable/core/exact_sum.hpp"
#include "sable/core/thread_team.hpp"
#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// Zeroes every grain's resultants (owned and ghosts), adds gravity, resets the evaluation's counts.
void clear_and_apply_gravity(System& sys);
// How dry scenes evaluate their grain pairs (cohesive scenes: always one pair at a time). Both give
// the same bits; `automatic` batches where the build has vectors of 4 or more doubles.
enum class PairKernel { automatic, batched, one_pair_at_a_time };
// The batched kernel pays for its gather and scatter with vector arithmetic: with AVX-512's 8
// doubles a vector (the default -march=native build on this machine) it is 1.6x the pair-at-a-time
// loop on the beads, with SSE2's 2 it is 15–25 % slower (docs/performance.md); AVX's 4 are batched
// too (vectorised, not timed). Both give the same bits.
#if defined(__AVX__)
inline constexpr bool kBatchContacts = true;
#else
inline constexpr bool kBatchContacts = false;
#endif

// The force evaluation in one traversal of the pair list's colored blocks: each thread first zeroes
// the grains of its share and adds gravity (in the traversal's parallel region, on the grains it
// then works on), then runs its blocks: a block's pairs, then the wall contacts of its grains while
// they are in the cache. A grain's contributions come in the order (color, block, pairs, walls);
// the walls' resultants are exact sums over threads and ranks. `kernel` picks batched or
// one-at-a-time evaluation of the dry pairs and of every wall contact (walls are never cohesive,
// so every scene can batch them); both give the same bits.
void compute_contact_forces(System& sys, NeighborSearch& nb, PairKernel kernel = PairKernel::automatic);
// compute_contact_forces in its two parts, which the stepping loop times apart (the second is a
// meeting of the ranks, where a rank that finished its contacts early waits for the others):
// this rank's contacts, with the walls' resultants summed over its threads,
struct WallResultants {
  std::vector<ExactSum3> force, torque;  // per wall, N and N m
};
// The ghosts' every-step update, in flight while this rank's forces start (Simulation): when one
// thread runs the traversal, the blocks that need no ghost run first (NeighborSearch::ghost_waits),
// asking arrived() after each, which lets the messages progress, until it says yes; then finish()
// writes the ghosts in and the other blocks run: the same bits as with the ghosts in from the start.
// Several threads traverse the early blocks (NeighborSearch::ghost_phase), then the main thread
// calls finish() between the threads' regions, then they traverse the late blocks.
struct GhostsInFlight {
  std::function<bool()> arrived;
  std::function<void()> finish;
};
// team: the traversal's threads are its own when it is running (core/thread_team.hpp). tail:
// what each thread does with its share once its forces are final (ThreadTail), run where the
// traversal allows it (several threads, no ghosts in flight, no near list's filter after it);
// *tail_ran says whether it did.
WallResultants contact_forces_of_rank(System& sys, NeighborSearch& nb, PairKernel kernel = PairKernel::automatic,
                                      const GhostsInFlight* in_flight = nullptr, ThreadTeam* team = nullptr,
                                      const ThreadTail* tail = nullptr, bool* tail_ran = nullptr);
// and those resultants summed over the ranks (exactly: the same bits on every rank) into the walls.
void sum_wall_resultants(System& sys, WallResultants resultants);
// Its two halves: the resultants as one vector (every wall's force, then every wall's torque), as
// one reduction sums them, and such a vector, summed, into the walls.
std::vector<ExactSum3> forces_then_torques(const System& sys, WallResultants resultants);
void set_wall_resultants(System& sys, std::span<const ExactSum3> forces_then_torques);
// The contact counts made by this force evaluation become the ones the next reads.
void finish_contact_counts(System& sys);
// Adds the water the bridges took and returned in this evaluation to the owned grains.
void apply_water_change(System& sys);
// Whether the scene's law holds water (its bridges take and return the grains' water).
bool holds_water(const System& sys);
// The every-step fields that the scene's laws read of a contact's other body: what every step's
// ghost update carries (Interaction::partner_fields).
FieldSet ghost_fields(const System& sys);

}  // namespace sable
