// The main of every test program: MPI for the program's lifetime, then GoogleTest. Run without
// mpirun, a test program is one rank; under mpirun its tests run on every rank, and a test fails
// if it fails on any rank. SABLE_TEST_ALL_RANKS=1 makes every rank report.
#include <gtest/gtest.h>

#include <cstdlib>

#include "sable/parallel/comm.hpp"


#if defined(__SANITIZE_ADDRESS__)
// Open MPI keeps allocations until the process ends; LeakSanitizer would fail every exit on them
// (the CI runs ASan with detect_leaks=0 for the same reason).
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

int main(int argc, char** argv) {
  sable::MpiSession mpi(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const sable::Comm world = sable::Comm::world();
  if (!world.root() && std::getenv("SABLE_TEST_ALL_RANKS") == nullptr) {
    // One report: the other ranks stay quiet unless something fails there.
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int rc = RUN_ALL_TESTS();
  return world.any(rc != 0) ? 1 : 0;
}
