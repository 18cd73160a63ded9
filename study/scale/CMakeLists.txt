# study/scale: studies beyond one run: resume, merge of shards, sweeps, regression, Slurm.
accelbench_library(study_scale
  PUBLIC_DEPS accelbench::study_engine accelbench::study_plot accelbench::study_io accelbench::study_scenario
              accelbench::study_sys nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)
