#include "sable/parallel/shared_window.hpp"
#include "sable/parallel/mpi_comm.hpp"

#include <omp.h>
#include <sched.h>

#include <exception>
#include <numeric>
#include <utility>

namespace sable {

namespace {

// Whether every rank of the node has a core for each of its threads: each on CPUs no other rank of
// it has (a launcher's binding, as mpirun --bind-to core) and as many as its threads, or, unbound,
// the node's threads no more than the CPUs each rank may use.
bool ranks_have_own_cores(MPI_Comm node) {
  cpu_set_t mine;
  CPU_ZERO(&mine);
  if (sched_getaffinity(0, sizeof mine, &mine) != 0) return false;
  int size = 1;
  MPI_Comm_size(node, &size);
  const int threads = omp_get_max_threads();
  std::vector<cpu_set_t> all(static_cast<std::size_t>(size));
  MPI_Allgather(&mine, sizeof mine, MPI_BYTE, all.data(), sizeof mine, MPI_BYTE, node);
  bool disjoint = true;
  for (std::size_t a = 0; a < all.size(); ++a) {
    disjoint = disjoint && CPU_COUNT(&all[a]) >= threads;
    for (std::size_t b = a + 1; b < all.size(); ++b) {
      cpu_set_t both;
      CPU_AND(&both, &all[a], &all[b]);
      disjoint = disjoint && CPU_COUNT(&both) == 0;
    }
  }
  int least = CPU_COUNT(&mine);
  MPI_Allreduce(MPI_IN_PLACE, &least, 1, MPI_INT, MPI_MIN, node);
  return disjoint || size * threads <= least;
}

}  // namespace

NodeGroup::NodeGroup(const Comm& comm) {
  const int n = comm.size();
  MPI_Comm_split_type(mpi_comm(comm), MPI_COMM_TYPE_SHARED, comm.rank(), MPI_INFO_NULL, &node_);
  MPI_Group all = MPI_GROUP_NULL, here = MPI_GROUP_NULL;
  MPI_Comm_group(mpi_comm(comm), &all);
  MPI_Comm_group(node_, &here);
  std::vector<int> ranks(static_cast<std::size_t>(n));
  std::iota(ranks.begin(), ranks.end(), 0);
  node_rank_.assign(static_cast<std::size_t>(n), MPI_UNDEFINED);
  MPI_Group_translate_ranks(all, n, ranks.data(), here, node_rank_.data());
  MPI_Group_free(&all);
  MPI_Group_free(&here);
  for (int& r : node_rank_)
    if (r == MPI_UNDEFINED) r = -1;
  waits_yield_ = !ranks_have_own_cores(node_);
}

NodeGroup::NodeGroup(NodeGroup&& o) noexcept
    : node_(std::exchange(o.node_, MPI_COMM_NULL)), node_rank_(std::move(o.node_rank_)), waits_yield_(o.waits_yield_) {}

NodeGroup& NodeGroup::operator=(NodeGroup&& o) noexcept {
  if (this != &o) {
    release();
    node_ = std::exchange(o.node_, MPI_COMM_NULL);
    node_rank_ = std::move(o.node_rank_);
    waits_yield_ = o.waits_yield_;
  }
  return *this;
}

NodeGroup::~NodeGroup() { release(); }

void NodeGroup::release() noexcept {
  if (node_ != MPI_COMM_NULL && std::uncaught_exceptions() == 0) MPI_Comm_free(&node_);
  node_ = MPI_COMM_NULL;
  node_rank_.clear();
}

int NodeGroup::size() const {
  int n = 0;
  if (node_ != MPI_COMM_NULL) MPI_Comm_size(node_, &n);
  return n;
}

SharedWindow::SharedWindow(const NodeGroup& group, std::size_t bytes) {
  MPI_Info info = MPI_INFO_NULL;
  MPI_Info_create(&info);
  MPI_Info_set(info, "alloc_shared_noncontig", "true");
  MPI_Win_allocate_shared(static_cast<MPI_Aint>(bytes), 1, info, group.raw(), &mine_, &window_);
  MPI_Info_free(&info);
  // One passive epoch for the window's life: the ranks load and store, MPI_Win_sync orders.
  MPI_Win_lock_all(MPI_MODE_NOCHECK, window_);
}

SharedWindow::SharedWindow(SharedWindow&& o) noexcept
    : window_(std::exchange(o.window_, MPI_WIN_NULL)), mine_(std::exchange(o.mine_, nullptr)) {}

SharedWindow& SharedWindow::operator=(SharedWindow&& o) noexcept {
  if (this != &o) {
    release();
    window_ = std::exchange(o.window_, MPI_WIN_NULL);
    mine_ = std::exchange(o.mine_, nullptr);
  }
  return *this;
}

SharedWindow::~SharedWindow() { release(); }

void SharedWindow::release() noexcept {
  if (window_ != MPI_WIN_NULL && std::uncaught_exceptions() == 0) {
    MPI_Win_unlock_all(window_);
    MPI_Win_free(&window_);
  }
  window_ = MPI_WIN_NULL;
  mine_ = nullptr;
}

std::byte* SharedWindow::of(int node_rank) const {
  MPI_Aint bytes = 0;
  int unit = 0;
  std::byte* base = nullptr;
  MPI_Win_shared_query(window_, node_rank, &bytes, &unit, &base);
  return base;
}

void SharedWindow::settle(const NodeGroup& group) const {
  MPI_Win_sync(window_);
  MPI_Barrier(group.raw());
  MPI_Win_sync(window_);
}

}  // namespace sable
