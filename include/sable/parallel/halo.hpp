// The particles a rank holds besides its own: migration of owned particles to the rank that owns
// their cell's block (with their contact history and water), the ghost copies of owned particles
// near another rank's blocks, and the every-step update of those copies. On one rank it does
// nothing at all.
//
// Why the results are the same bits on any number of ranks: a ghost is a bitwise copy of its
// owner's particle, every pair with an owned particle is present on its rank (ghosts cover all
// cells within a grain's search span of owned ones), and the pair loop visits a particle's pairs in
// the order (color, block, cell, id) of the one global grid (docs/ARCHITECTURE.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sable/neighbor/cell_grid.hpp"
#include "sable/neighbor/contact_history.hpp"
#include "sable/neighbor/search_range.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/parallel/decomposition.hpp"
#include "sable/parallel/node_channels.hpp"
#include "sable/parallel/particle_packing.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable {

struct HaloStats {
  double imbalance = 1.0;       // largest rank work / mean rank work, at the last rebuild
  double ghost_fraction = 0.0;  // ghosts / owned particles, over all ranks
  std::int64_t repartitions = 0;
  std::int64_t migrated = 0;    // particles that changed owner, cumulative over all ranks
  std::int64_t speed_repartitions = 0;  // of the repartitions, those asked for by the ranks' speeds
  // Ghosts whose every-step update lands straight in their slots, over all ranks' ghosts: those
  // of a rank that sends a run of consecutive slots in their order (all of them with two ranks).
  double in_place_fraction = 0.0;
  // Of the ghosts, those whose update comes through a node channel (shared memory), over all ranks.
  double channel_fraction = 0.0;
};

class Halo {
 public:
  Halo() = default;
  // rebalance_threshold: repartition at a rebuild when the imbalance exceeds it.
  // range: how far from its cell a grain can have partners (the ghost layer's depth per grain).
  // block_edge: cells per edge of the partition's blocks (0: partition_block_edge chooses).
  // node_channels: the every-step update between ranks of one node goes through shared memory
  // (parallel/node_channels.hpp) rather than MPI messages; the same bytes either way.
  Halo(const Comm& comm, const CellGrid& grid, const SearchRange& range, double rebalance_threshold, int block_edge = 0,
       bool node_channels = true);

  bool active() const { return comm_.size() > 1; }
  // Forgets the ghosts (before migration).
  void drop_ghosts(ParticleStore& p);
  // Repartitions if due, then moves every owned particle to the owner of its cell, with the
  // history entries it is part of (merged into the receivers' archives).
  void migrate(ParticleStore& p, HistoryArchives& history);
  // The next migration repartitions, giving rank r the fraction shares[r] of the work (the same
  // on every rank): a balance by the ranks' measured speeds (Simulation). Later repartitions keep
  // these shares.
  void repartition_with_shares(std::vector<double> shares);
  // Appends ghost copies from the other ranks, sorted by (cell, id) in the cell order of
  // `traversal` (the neighbor search's grid, with its blocks); owned particles must be sorted in
  // that order. The senders then hold a rank's ghosts in the order it does, so a rank whose
  // ghosts from one sender are a run of slots (all of them, with two ranks) gets their updates
  // straight into those slots.
  void build_ghosts(ParticleStore& p, const CellGrid& traversal);
  // Refreshes every every_step field of the ghosts (positions, velocities, spins, contact
  // counts, water): what probes read.
  void update_ghosts(ParticleStore& p);
  // An update in two parts, so that a rank computes what needs no ghost while the update travels:
  // start packs and sends the owned grains' fields; ghosts_arrived() lets the messages progress
  // and says whether the ghosts' fields are all in; finish writes them into the ghosts (waiting for them
  // if need be). Between start and finish the ghosts' updated fields are undefined: a message
  // whose ghosts are consecutive slots in its order lands in them as it arrives, inside any MPI
  // call of this thread (the others are unpacked by finish). `what`: a ghost_update of the
  // fields the step's laws read of a partner (ghost_fields in sim/forces.hpp).
  void start_ghost_update(ParticleStore& p, Carry what);
  bool ghosts_arrived();
  void finish_ghost_update(ParticleStore& p);

  const HaloStats& stats() const { return stats_; }
  const Decomposition& decomposition() const { return decomp_; }

 private:
  std::vector<std::int64_t> block_work(const ParticleStore& p) const;
  // After a ghost build: channels that hold every update message to a rank of this node.
  std::int64_t fit_channels(const ParticleStore& p);

  Comm comm_ = Comm::self();
  CellGrid grid_;
  SearchRange range_;
  Decomposition decomp_;
  double threshold_ = 1.2;
  double balanced_to_ = 1.0;  // imbalance right after the last partition
  std::vector<double> asked_shares_;  // for the next migration's repartition (empty: none asked)
  HaloStats stats_;
  // Exchange plan, valid between rebuilds: owned indices sent to each rank, ghost slots filled from it.
  std::vector<std::vector<std::uint32_t>> send_;
  std::vector<std::vector<std::uint32_t>> recv_;
  // Per rank: its ghosts here are the slots recv_[r].front() onwards, in order (no unpacking).
  std::vector<char> in_place_;
  // The update's messages, kept from step to step so that a step allocates nothing.
  std::vector<std::vector<std::byte>> update_send_;
  std::vector<std::vector<std::byte>> update_recv_;
  std::vector<Comm::ConstSegments> update_send_segments_;
  std::vector<Comm::Segments> update_recv_segments_;
  // The update in flight: its receives until finish_ghost_update, its sends until the next update
  // packs into their buffers again (a rank need not wait for its neighbours to have read them).
  PendingExchange update_;
  // The update's channels to the ranks of this node, grown at a ghost build when a message outgrows them.
  bool use_channels_ = true;
  NodeChannels channels_;
  Carry update_carry_ = Carry::ghost_update(FieldSet::all());
  bool update_started_ = false;
};

}  // namespace sable
