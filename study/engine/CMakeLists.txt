# study/engine: one trial, the calibration pipeline, the estimator registry and external
# estimators, the Monte Carlo loop, its summary and the Cramér–Rao bound.
accelbench_library(study_engine
  PUBLIC_DEPS accelbench::study_plot accelbench::study_io accelbench::study_scenario accelbench::study_sys
              accelbench::model accelbench::sim accelbench::calib nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)
