find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# The suites that exercise threads. The ThreadSanitizer stage (scripts/test.sh --tsan) builds
# the target tsan_tests and runs exactly the tests labelled tsan (ctest -L tsan); a suite added
# here is in that stage, whatever its name. A ThreadSanitizer build compiles only the test files
# that define these suites (found by their TEST lines), since it runs nothing else.
set(_tsan_suites_model ParallelDeterminism)
set(_tsan_suites_sim ParallelSim)
set(_tsan_suites_study ParallelMonteCarlo ParallelMonteCarloExternal ParallelRegress ParallelRead)
add_custom_target(tsan_tests)
# Suites too long for the sanitizer stage (scripts/test.sh runs ctest -LE slow there): label
# <area>_slow, which -L slow and -LE slow both match.
set(_slow_suites_app RealCorpusSlow ReducedAccuracySlow ThermalMonteCarloSlow)
# DesignRunSlow: schedule searches checked against Monte Carlo of every preset (minutes under ASan;
# the design code's paths are in the sanitizer stage through DesignCli, DesignSearch and DesignRun).
# GlsAccuracySlow: 300-trial studies of the GLS fits (their code is there through tests/calib's
# Gls suite and CrlbColoured).
# MeansLevelSlow: 2,000-trial studies at both fidelities (the drawing and the study path are in the
# sanitizer stage through MeansLevel).
# RngSlow: the generator's normality on 10⁸ draws and independence across streams (seconds in
# Release; nothing a sanitizer would find that Rng does not reach).
set(_slow_suites_model RngSlow)
set(_slow_suites_study MonteCarloAccuracySlow NoiseAccuracySlow DesignRunSlow GlsAccuracySlow MeansLevelSlow)
set(_sanitized 0)  # ACCELBENCH_TEST_SANITIZED in the tests
if(ACCELBENCH_SANITIZE)
  set(_sanitized 1)
endif()
set(_tsan_build OFF)
if(ACCELBENCH_SANITIZE MATCHES "thread")
  set(_tsan_build ON)
endif()

# One test executable per folder of the house plan: tests/<area>/*.cpp -> test_<area>.
function(accelbench_test_area area)
  file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp")
  if(_tsan_build)
    if(NOT DEFINED _tsan_suites_${area})
      return()
    endif()
    list(JOIN _tsan_suites_${area} "|" _alternatives)
    set(_held "")
    foreach(_src ${_srcs})
      file(STRINGS ${_src} _defines REGEX "^TEST(_F|_P)?\\((${_alternatives}),")
      if(_defines)
        list(APPEND _held ${_src})
      endif()
    endforeach()
    set(_srcs ${_held})
  endif()
  if(NOT _srcs)
    return()
  endif()
  add_executable(test_${area} ${_srcs})
  # One TU per test file even under ACCELBENCH_UNITY: the files share helper names in their
  # anonymous namespaces (read_json, harness, scratch, ...), which one batch would redefine.
  set_target_properties(test_${area} PROPERTIES UNITY_BUILD OFF)
  target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${area} PRIVATE
    ACCELBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ACCELBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ACCELBENCH_EXE="$<TARGET_FILE:accelbench>"
    ACCELBENCH_VERSION="${PROJECT_VERSION}"
    ACCELBENCH_TEST_SANITIZED=${_sanitized})
  accelbench_warnings(test_${area})
  # An area may have both: the tsan suites, the slow suites, and the rest, each test in one.
  set(_rest "")
  if(DEFINED _tsan_suites_${area})
    list(TRANSFORM _tsan_suites_${area} APPEND ".*" OUTPUT_VARIABLE _patterns)
    list(JOIN _patterns ":" _filter)
    # One label, <area>_tsan: a list value does not reach ctest through gtest_discover_tests;
    # ctest -L takes a regular expression, so -L tsan and -L <area> both select these.
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 TEST_FILTER "${_filter}"
      PROPERTIES LABELS ${area}_tsan)
    add_dependencies(tsan_tests test_${area})
    list(APPEND _rest ${_patterns})
  endif()
  if(DEFINED _slow_suites_${area})
    list(TRANSFORM _slow_suites_${area} APPEND ".*" OUTPUT_VARIABLE _patterns)
    list(JOIN _patterns ":" _filter)
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 TEST_FILTER "${_filter}"
      PROPERTIES LABELS ${area}_slow TIMEOUT 900)
    list(APPEND _rest ${_patterns})
  endif()
  if(_rest)
    list(JOIN _rest ":" _filter)
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${_filter}" PROPERTIES LABELS ${area})
  else()
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
  endif()
endfunction()

accelbench_test_area(model accelbench::model)
accelbench_test_area(sim accelbench::sim accelbench_bullet)
accelbench_test_area(calib accelbench::calib Ceres::ceres)
accelbench_test_area(study accelbench::study nlohmann_json::nlohmann_json yaml-cpp fmt::fmt)
accelbench_test_area(app accelbench::study nlohmann_json::nlohmann_json yaml-cpp fmt::fmt)
if(TARGET test_app)
  add_dependencies(test_app accelbench)
  # forkpty (the progress bar on a pseudo-terminal): libutil, part of libc since glibc 2.34.
  target_link_libraries(test_app PRIVATE util)
endif()

# Writes the real-data corpus (tests/support/real_corpus.hpp) for the figures of docs/real-data.md.
add_executable(write_real_corpus support/write_real_corpus.cpp)
target_link_libraries(write_real_corpus PRIVATE accelbench::model)
target_include_directories(write_real_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
accelbench_warnings(write_real_corpus)

# Shell-level tests (install/consumer, CLI, scripts): tests/cmake/*.cmake and tests/shell/*.sh
file(GLOB _shell CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/shell/*.sh")
foreach(script ${_shell})
  get_filename_component(_name ${script} NAME_WE)
  add_test(NAME shell.${_name} COMMAND bash ${script})
  set(_env "ACCELBENCH_EXE=$<TARGET_FILE:accelbench>;ACCELBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR};ACCELBENCH_BINARY_DIR=${PROJECT_BINARY_DIR}")
  if(ACCELBENCH_SANITIZE)
    # A resumed study equals the uninterrupted one at any length; under a sanitizer's 10-20x
    # slow-down a shorter one (still interrupted after 100 of its trials) keeps the stage short.
    list(APPEND _env "RESUME_TRIALS=1000")
  endif()
  set_tests_properties(shell.${_name} PROPERTIES
    ENVIRONMENT "${_env}"
    LABELS shell SKIP_RETURN_CODE 77)
endforeach()

# The benchmarks, once each, small and untimed (bench/smoke.hpp): CI sees that they build and run.
get_property(_benches GLOBAL PROPERTY ACCELBENCH_BENCHES)
foreach(_b ${_benches})
  add_test(NAME bench.${_b} COMMAND ${_b} --benchmark_min_time=0.001)
  set_tests_properties(bench.${_b} PROPERTIES ENVIRONMENT "ACCELBENCH_BENCH_SMOKE=1" LABELS bench)
endforeach()

add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/install_consumer.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS install)
