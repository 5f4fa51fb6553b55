find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per source folder, mirroring src/.
add_library(sable_test_main STATIC support/mpi_main.cpp)
target_link_libraries(sable_test_main PUBLIC sable_core GTest::gtest)

function(sable_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sable_test_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Unit tests run single-threaded (ctest runs two at once on two cores); threading has its own tests below.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" ENVIRONMENT "OMP_NUM_THREADS=1")
endfunction()

file(GLOB LAW_TESTS CONFIGURE_DEPENDS laws/*_test.cpp)
file(GLOB NEIGHBOR_TESTS CONFIGURE_DEPENDS neighbor/*_test.cpp)
file(GLOB SIM_TESTS CONFIGURE_DEPENDS sim/*_test.cpp walls/*_test.cpp)
file(GLOB CORE_TESTS CONFIGURE_DEPENDS core/*_test.cpp)
file(GLOB SCENE_TESTS CONFIGURE_DEPENDS scene/*_test.cpp io/*_test.cpp app/*_test.cpp)
sable_test(core_tests ${CORE_TESTS})
sable_test(laws_tests ${LAW_TESTS})
sable_test(neighbor_tests ${NEIGHBOR_TESTS})
sable_test(sim_tests ${SIM_TESTS})
file(GLOB SHEAR_TESTS CONFIGURE_DEPENDS shear/*_test.cpp)
sable_test(scene_tests ${SCENE_TESTS})
sable_test(shear_tests ${SHEAR_TESTS})
target_compile_definitions(shear_tests PRIVATE SABLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(laws_tests PRIVATE SABLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(scene_tests PRIVATE SABLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SABLE_BINARY="$<TARGET_FILE:sable>")
add_dependencies(scene_tests sable)

# Tests whose point is threading: also run in the TSan build, which runs no unit tests.
# The neighbor tests that follow the default thread count run again at two threads in every build.
add_test(NAME threaded.neighbor.omp2 COMMAND neighbor_tests)
set_tests_properties(threaded.neighbor.omp2 PROPERTIES LABELS "threaded" ENVIRONMENT "OMP_NUM_THREADS=2")
# Label "rerun": the unit runs of the neighbor tests and of the tests that set their thread counts
# themselves, once more for TSan only (the Release and ASan presets leave them out: same runs).
add_test(NAME threaded.neighbor.omp1 COMMAND neighbor_tests)
add_test(NAME threaded.determinism COMMAND sim_tests --gtest_filter=*Determinism*)
add_test(NAME threaded.thread_team COMMAND core_tests --gtest_filter=ThreadTeam.*)
add_test(NAME threaded.kick_drift_shares COMMAND sim_tests --gtest_filter=KickDriftShares.*)
set_tests_properties(threaded.neighbor.omp1 threaded.determinism threaded.thread_team threaded.kick_drift_shares
                     PROPERTIES LABELS "threaded;rerun" ENVIRONMENT "OMP_NUM_THREADS=1")

# Ranks × threads: the same bits on any decomposition (the 2-core CI smoke test of the MPI design).
# More than two ranks oversubscribe this machine, for correctness only.
file(GLOB PARALLEL_TESTS CONFIGURE_DEPENDS parallel/*_test.cpp)
add_executable(parallel_tests ${PARALLEL_TESTS})
target_link_libraries(parallel_tests PRIVATE sable_test_main)
target_include_directories(parallel_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(SABLE_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
# COST (a guess at the seconds, more ranks longer) starts the long runs first on a clean clone,
# which has no timings of its own yet, so that short unit tests fill the other core beside them.
foreach(ranks 1 2 3 4)
  foreach(threads 1 2)
    math(EXPR cost "10 * ${ranks} * ${threads}")
    # The law grid (law_grid_test.cpp) checks bits, which the sanitizer builds need not repeat on
    # every decomposition: there it runs on one and two ranks.
    set(filter "")
    if(SABLE_SANITIZE AND ranks GREATER 2)
      set(filter "--gtest_filter=-*LawGrid*")
    endif()
    add_test(NAME mpi.np${ranks}.omp${threads}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe --bind-to none
                     -x OMP_NUM_THREADS=${threads} -x OMP_WAIT_POLICY=passive $<TARGET_FILE:parallel_tests> ${filter})
    set_tests_properties(mpi.np${ranks}.omp${threads} PROPERTIES LABELS "mpi" TIMEOUT 900
                         ENVIRONMENT "${SABLE_MPI_ENV};OMP_NUM_THREADS=${threads}" PROCESSORS ${ranks}
                         COST ${cost})
  endforeach()
endforeach()
foreach(ranks 2 3)
  add_test(NAME mpi.cli.np${ranks}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/mpi_cli_test.sh $<TARGET_FILE:sable> ${MPIEXEC_EXECUTABLE}
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/two_stages.yaml ${ranks})
  set_tests_properties(mpi.cli.np${ranks} PROPERTIES LABELS "mpi" TIMEOUT 600 PROCESSORS 2
                       ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endforeach()
# scenes/settle.yaml as shipped (the README's example) on 2 and 3 ranks: the bits of one rank.
# Label "long": about 1.5 min in Release, left out of the sanitizer builds.
add_test(NAME mpi.settle_scene
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/settle_ranks_test.sh $<TARGET_FILE:sable> ${MPIEXEC_EXECUTABLE}
                 ${PROJECT_SOURCE_DIR}/scenes/settle.yaml 2 3)
set_tests_properties(mpi.settle_scene PROPERTIES LABELS "mpi;long" TIMEOUT 900 PROCESSORS 2 COST 60
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
add_test(NAME mpi.direct_shear.np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shear/mpi_direct_shear_test.sh $<TARGET_FILE:sable> ${MPIEXEC_EXECUTABLE}
                 ${PROJECT_SOURCE_DIR}/scenes/casagrande-coh1.yaml 2)
set_tests_properties(mpi.direct_shear.np2 PROPERTIES LABELS "mpi" TIMEOUT 900 PROCESSORS 2 COST 30
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
add_test(NAME mpi.direct_shear.restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shear/restart_shear_test.sh $<TARGET_FILE:sable> ${MPIEXEC_EXECUTABLE}
                 ${PROJECT_SOURCE_DIR}/scenes/casagrande-coh1.yaml 2)
set_tests_properties(mpi.direct_shear.restart PROPERTIES LABELS "mpi" TIMEOUT 900 PROCESSORS 2 COST 30
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")

# A benchmark's bad flags: a clear error and exit code 2, nothing measured.
if(SABLE_BUILD_BENCH)
  add_test(NAME bench.scaling_model.flags
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/scaling_model_flags_test.sh $<TARGET_FILE:sable_bench_scaling_model>)
  set_tests_properties(bench.scaling_model.flags PROPERTIES LABELS "unit" TIMEOUT 120)
endif()

# The folders include one another in one direction only, and a scene's header pulls in no MPI.
find_program(SABLE_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SABLE_PYTHON3)
  add_test(NAME layers COMMAND ${SABLE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(layers PROPERTIES LABELS "unit" TIMEOUT 60)
endif()

# Signals during a run (SIGTERM, SIGINT: checkpoint and clean exit; SIGKILL: snapshots stay valid).
add_test(NAME app.signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/signal_test.sh $<TARGET_FILE:sable>
                                  ${CMAKE_CURRENT_SOURCE_DIR}/data/two_stages.yaml)
set_tests_properties(app.signals PROPERTIES LABELS "unit" TIMEOUT 600 COST 40 ENVIRONMENT "OMP_NUM_THREADS=1")

# The scene parser's fuzz target: replayed on the kept inputs in every build; with libFuzzer in
# the `fuzz` preset (scripts/fuzz.sh).
if(SABLE_SANITIZE STREQUAL "fuzzer")
  add_executable(scene_fuzz fuzz/scene_fuzz.cpp)
  target_link_libraries(scene_fuzz PRIVATE sable_core)
  target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer)
else()
  add_executable(fuzz_replay fuzz/scene_fuzz.cpp fuzz/replay_main.cpp)
  target_link_libraries(fuzz_replay PRIVATE sable_core)
  add_test(NAME fuzz_regressions COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions)
  set_tests_properties(fuzz_regressions PROPERTIES LABELS "unit" TIMEOUT 300)
endif()
