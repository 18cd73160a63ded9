# study/io: readers and writers of every file the tool reads or writes (readings, truth,
# results, trials.csv, reports).
accelbench_library(study_io
  PUBLIC_DEPS accelbench::study_scenario accelbench::study_sys accelbench::model accelbench::sim accelbench::calib
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)
