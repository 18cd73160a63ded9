#pragma once
// Monte Carlo draws: the scenario keys a `montecarlo.draw:` section may name, and the sensor
// of one trial with every draw applied.
//
//   normal   v = a + b · z,        z ~ N(0, 1)
//   uniform  v = a + (b − a) · u,  u ~ U[0, 1)
//   fixed    v = a
//   each from its own stream RandomStream(seed, trial, "draw:" + key), key e.g. "sensor.bias_mg[1]",
//   so a trial's sensor depends on (seed, trial) only, not on the order trials run in.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "accelbench/model/params.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// One drawable key (a per-axis value, or the six misalignment angles) and how one drawn
/// scalar, in SI, is written into the sensor parameters.
struct Drawable {
  std::string key;   ///< e.g. "sensor.bias_mg"
  int dims = 3;      ///< values it holds (indices 0 … dims − 1)
  double to_si = 1;  ///< file unit → SI
  std::function<void(model::SensorParams&, int index, double value_si)> set;
};

/// The drawable key named key, or nullptr.
const Drawable* find_drawable(std::string_view key);

/// Keys a Monte Carlo `draw:` section accepts (e.g. "sensor.bias_mg", "sensor.misalignment_deg").
std::vector<std::string> drawable_keys();

/// The sensor parameters of one Monte Carlo trial: scenario.sensor with every montecarlo draw
/// applied. Each draw uses its own stream RandomStream(seed, trial, "draw:" + draw.key).
/// (The turn-on bias is drawn by model::simulate_readings from the same (seed, trial).)
model::SensorParams sensor_for_trial(const Scenario& scenario, std::uint64_t trial);

}  // namespace accelbench::study
