cmake_minimum_required(VERSION 3.25)
project(sable VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(SABLE_SANITIZE "" CACHE STRING "Sanitizers: empty, address (ASan+UBSan), thread (TSan) or fuzzer (libFuzzer coverage + ASan+UBSan, clang)")
option(SABLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SABLE_BUILD_BENCH "Build the benchmarks" ON)
# On by default: the dry pair kernel is written to vectorise, and with AVX-512 it runs 1.6x the
# speed of the generic x86-64 build (docs/performance.md). Off for a cluster whose login and compute
# nodes differ; both builds give the same bits (no contraction, see sable_flags).
option(SABLE_NATIVE "Optimise for the building machine (-march=native)" ON)

find_package(OpenMP REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX C)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)

# Warnings are errors; floating point is never reassociated or contracted, so that vector and
# scalar code, and every thread count, give the same bits (docs/ARCHITECTURE.md, Determinism).
# -fno-math-errno changes no result (sqrt is exactly rounded either way; nothing reads errno): it
# lets sqrt be one instruction instead of a call guarded by a branch (docs/performance.md).
add_library(sable_flags INTERFACE)
target_compile_options(sable_flags INTERFACE -Wall -Wextra -Werror -ffp-contract=off -fno-fast-math -fno-math-errno)
if(SABLE_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SABLE_HAS_MARCH_NATIVE)
  if(SABLE_HAS_MARCH_NATIVE)
    target_compile_options(sable_flags INTERFACE -march=native)
  else()
    message(WARNING "SABLE_NATIVE: the compiler does not take -march=native; building for its default target")
  endif()
endif()
if(SABLE_SANITIZE STREQUAL "address")
  target_compile_options(sable_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(sable_flags INTERFACE -fsanitize=address,undefined)
elseif(SABLE_SANITIZE STREQUAL "fuzzer")
  target_compile_options(sable_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(sable_flags INTERFACE -fsanitize=address,undefined)
elseif(SABLE_SANITIZE STREQUAL "thread")
  target_compile_options(sable_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(sable_flags INTERFACE -fsanitize=thread)
endif()

file(GLOB_RECURSE SABLE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER SABLE_SOURCES EXCLUDE REGEX "src/app/main\\.cpp$")
add_library(sable_core STATIC ${SABLE_SOURCES})
target_include_directories(sable_core PUBLIC include ${METIS_INCLUDE_DIR})
target_compile_definitions(sable_core PUBLIC SABLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(sable_core PUBLIC sable_flags OpenMP::OpenMP_CXX MPI::MPI_CXX MPI::MPI_C
  HDF5::HDF5 Eigen3::Eigen yaml-cpp ${METIS_LIBRARY})

add_executable(sable src/app/main.cpp)
target_link_libraries(sable PRIVATE sable_core)
if(TARGET CLI11::CLI11)
  target_link_libraries(sable PRIVATE CLI11::CLI11)
endif()

if(SABLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SABLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
