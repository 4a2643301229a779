cmake_minimum_required(VERSION 3.16)
project(skelsym VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Approximate intrinsic reflection symmetry of articulated shapes")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Release keeps -O2 *without* NDEBUG by default ("RelWithChecks"): CGAL's preconditions
# stay on, which is how PITFALLS.md says to test. Users may pass -DCMAKE_BUILD_TYPE=Release.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithChecks CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELWITHCHECKS "-O2 -g0" CACHE STRING "O2 with assertions on")
# project() already creates an *empty* cache entry for the flags of the build type given on the
# command line (-DCMAKE_BUILD_TYPE=RelWithChecks on a fresh configure), which the set() above
# does not override: that build was silently -O0 (measured 4x slower symmetrization).
if(CMAKE_CXX_FLAGS_RELWITHCHECKS STREQUAL "")
  set(CMAKE_CXX_FLAGS_RELWITHCHECKS "-O2 -g0" CACHE STRING "O2 with assertions on" FORCE)
endif()

option(SKELSYM_BUILD_TESTS "Build the test suite" ON)
option(SKELSYM_BUILD_TOOLS "Build the command-line tools" ON)
option(SKELSYM_BUILD_BENCH "Build the benchmark programs" ON)
option(SKELSYM_WERROR "Treat warnings as errors" OFF)
option(SKELSYM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

# include(CTest) must come before find_package(CGAL): CGAL sets BUILD_TESTING=OFF.
if(SKELSYM_BUILD_TESTS)
  include(CTest)
endif()

find_package(CGAL REQUIRED)
# After CGAL, its Find modules shadow others: CONFIG everywhere, no versions (PITFALLS.md).
find_package(Eigen3 3.3 REQUIRED CONFIG)
# CGAL_Eigen3_support reads EIGEN3_FOUND / EIGEN3_INCLUDE_DIR; Eigen's config sets the former.
set(EIGEN3_INCLUDE_DIR "${EIGEN3_INCLUDE_DIRS}")
include(CGAL_Eigen3_support)
if(NOT TARGET CGAL::Eigen3_support)
  message(FATAL_ERROR "CGAL::Eigen3_support not available (MCF skeletonization needs it)")
endif()
find_package(OpenMesh REQUIRED CONFIG)
find_package(nanoflann REQUIRED CONFIG)

include(cmake/SkelsymWarnings.cmake)

set(SKELSYM_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared public test meshes")
set(SKELSYM_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH "Bundled example data")

add_subdirectory(src)

if(SKELSYM_BUILD_TOOLS)
  find_package(CLI11 REQUIRED CONFIG)
  find_package(nlohmann_json REQUIRED CONFIG)
  add_subdirectory(tools)
endif()

if(SKELSYM_BUILD_TESTS AND BUILD_TESTING)
  find_package(Catch2 REQUIRED CONFIG)
  add_subdirectory(tests)
endif()

if(SKELSYM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/SkelsymInstall.cmake)
