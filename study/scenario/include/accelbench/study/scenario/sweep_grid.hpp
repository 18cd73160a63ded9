#pragma once
// The grid of a sweep: one axis per --vary key=START:STOP:STEPS[:log|:lin].
//
//   lin: v_j = START + j (STOP − START)/(STEPS − 1)
//   log: v_j = START (STOP/START)^(j/(STEPS − 1))        START, STOP > 0
//   j = 0 … STEPS−1; STEPS = 1 gives START alone (then STOP must equal START).
#include <string>
#include <vector>

namespace accelbench::study {

struct VaryAxis {
  std::string key;  ///< scenario key path, as for --set (e.g. sensor.noise_density_ug_rthz)
  double start = 0.0;
  double stop = 0.0;
  int steps = 1;
  bool log = false;
  std::vector<double> values() const;
};

/// Parses one --vary expression. Throws Error naming the text, the field and what was
/// expected. Never accepts NaN/inf, STEPS < 1 or > 10000, or a log axis through zero.
VaryAxis parse_vary(const std::string& text);

/// One grid point: a value per axis, in axis order.
struct GridPoint {
  std::vector<double> values;
  /// "--set" overrides of this point: key=value with the shortest exact decimal of value.
  std::vector<std::string> overrides(const std::vector<VaryAxis>& axes) const;
};

/// The Cartesian product of the axes, the last axis varying fastest. Throws Error when
/// there are no axes, a key repeats, or the grid exceeds 100000 points.
std::vector<GridPoint> make_grid(const std::vector<VaryAxis>& axes);

}  // namespace accelbench::study
