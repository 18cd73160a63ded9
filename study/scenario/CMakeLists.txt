# study/scenario: the typed Scenario, its YAML loader, --set key paths, sweep grids, the
# Monte Carlo draws of a trial's sensor.
accelbench_library(study_scenario
  PUBLIC_DEPS accelbench::study_sys accelbench::model accelbench::sim accelbench::calib Eigen3::Eigen
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp fmt::fmt)
