# libFuzzer targets (clang only). scripts/common.sh configures build-asan with clang and
# -DACCELBENCH_FUZZ=ON, instruments the libraries (-fsanitize=fuzzer-no-link,address,undefined);
# scripts/fuzz.sh runs each target for a bounded time from tests/fuzz/corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ACCELBENCH_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++); got ${CMAKE_CXX_COMPILER_ID}")
endif()

# The targets reach the scenario and io parts of study/ only (not the Monte Carlo, plots,
# Slurm or external estimators), instrumented like every library of this build; fuzz_writers
# also the plot and Slurm script writers (pure text: nothing is written or run) and yaml-cpp,
# which reads its YAML back.
add_custom_target(fuzz_targets)
foreach(target fuzz_scenario fuzz_readers fuzz_expressions fuzz_writers)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE accelbench::study_scenario accelbench::study_io)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  accelbench_warnings(${target})
  add_dependencies(fuzz_targets ${target})
endforeach()
target_link_libraries(fuzz_writers PRIVATE accelbench::study_plot accelbench::study_scale yaml-cpp)
