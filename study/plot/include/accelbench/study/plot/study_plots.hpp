#pragma once
// Figures of a Monte Carlo run: error histograms per parameter with the CRLB normal overlaid,
// and the tilt error per pose before and after calibration (first trial of the run).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accelbench/study/io/calibration_check.hpp"
#include "accelbench/study/plot/plot.hpp"

namespace accelbench::study {

struct TiltTable {
  struct Row {
    int pose = 0;
    double before_deg = 0.0;
    std::vector<double> after_deg;  ///< per method (NaN: the method gives no correction)
  };
  std::vector<std::string> methods;
  std::vector<Row> rows;
  std::uint64_t trial = 0;
};

/// Writes DIR/hist_<method>_<group>.png/.svg (a panel per parameter: counts of the errors in
/// fixed bins, the count the N(0, crlb_sd²) normal predicts; the name through file_name_component,
/// sys/quote.hpp) and DIR/tilt.png/.svg, through study/plot.hpp. Histograms stream trials.csv
/// (memory flat in the trial count). Returns the figure paths written; without gnuplot only the
/// data and scripts are written.
std::vector<std::string> write_study_plots(const std::string& dir, const nlohmann::ordered_json& summary,
                                           const std::string& trials_csv, const TiltTable& tilt);

/// calibrate's residuals figure: per pose of the primary fit, the norm error of its interval mean
/// before (raw readings, m/s² only) and after the correction in noise-σ units, the ±3 σ band
/// dashed, flagged poses marked. title is markup (escape the names in it).
plot::Figure residuals_figure(const CheckReport& report, const std::string& title);

}  // namespace accelbench::study
