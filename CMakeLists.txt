cmake_minimum_required(VERSION 3.22)
project(accelbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ACCELBENCH_BUILD_TESTS "Build the test suite" ON)
option(ACCELBENCH_BUILD_BENCH "Build the Google Benchmark targets" ON)
set(ACCELBENCH_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined or thread")
option(ACCELBENCH_FUZZ "Build libFuzzer targets (clang only)" OFF)
# Unity (jumbo) builds: each batch of a library's or the CLI's sources is one translation unit,
# so the heavy headers (Eigen, Ceres, nlohmann_json) are parsed and their templates instantiated
# once per batch, not once per file (about a third less compile time). On by default, so what
# CI builds and tests is what a user builds. The test executables stay one TU per file
# (tests/CMakeLists.txt). -DACCELBENCH_UNITY=OFF builds every file on its own.
option(ACCELBENCH_UNITY "Unity (jumbo) builds of the libraries and the CLI" ON)
set(ACCELBENCH_UNITY_BATCH 8 CACHE STRING "Sources per unity translation unit (ACCELBENCH_UNITY)")
if(ACCELBENCH_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${ACCELBENCH_UNITY_BATCH})
endif()

include(GNUInstallDirs)
include(cmake/AccelbenchDeps.cmake)
include(cmake/AccelbenchWarnings.cmake)

add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(calib)
add_subdirectory(study)
add_subdirectory(app)

if(ACCELBENCH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ACCELBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ACCELBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(cmake/AccelbenchInstall.cmake)
