# study/: everything above the calibrators, in parts that build on each other one way:
#   sys ← scenario ← io ← plot ← engine ← scale
# Each part is a library whose link line names the parts below it and nothing above, so an
# include that runs back up does not link. accelbench::study is all of them (the CLI, tests).
foreach(part sys scenario io plot engine scale)
  add_subdirectory(${part})
endforeach()

add_library(accelbench_study INTERFACE)
add_library(accelbench::study ALIAS accelbench_study)
set_target_properties(accelbench_study PROPERTIES EXPORT_NAME study)
target_link_libraries(accelbench_study INTERFACE accelbench::study_sys accelbench::study_scenario
  accelbench::study_io accelbench::study_plot accelbench::study_engine accelbench::study_scale)
