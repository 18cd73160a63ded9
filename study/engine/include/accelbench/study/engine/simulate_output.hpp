#pragma once
// `accelbench simulate`: one trial of a scenario written to a directory, as one transaction.
//
// The scenario is loaded and the memory its simulation implies checked against max_memory
// (engine/memory_estimate.hpp) before anything is written; the files are made in a staging
// directory beside --out and renamed onto it once all are complete (sys/output_dir.hpp:
// StagedOutputDir), so an interrupted or failed simulate leaves the old --out (or none) and no
// temporary files, never a directory whose imu.csv and injected.yaml come from different runs.
// An earlier simulate output is replaced only with force; a directory holding anything else is
// refused.
//
//   imu.csv (EuRoC, with the ideal rates), truth.csv, injected.yaml, schedule.csv, scenario.json
//   (the scenario as resolved), readings.png/svg (and their .gp/.dat) with the dwells shaded
#include <cstdint>
#include <string>
#include <vector>

namespace accelbench::study {

struct SimulateRequest {
  std::string scenario_path;
  std::vector<std::string> sets;
  std::uint64_t trial = 0;
  std::string out_dir;
  bool force = false;
  std::string max_memory;  ///< "": the default (sys/memory.hpp)
};

struct SimulateSummary {
  std::string name, out_dir;
  std::uint64_t trial = 0, seed = 0;
  std::size_t poses = 0, samples = 0;
  double sample_rate_hz = 0.0, duration_s = 0.0;
  bool plotted = false;
  std::string plot_message;  ///< why there is no figure
};

SimulateSummary write_simulation(const SimulateRequest& request);

}  // namespace accelbench::study
