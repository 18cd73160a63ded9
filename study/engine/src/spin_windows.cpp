#include "accelbench/study/engine/spin_windows.hpp"

#include <cmath>
#include <string>

namespace accelbench::study {

std::vector<calib::SpinWindow> spin_windows(const sim::ScheduleSpec& spec,
                                            const sim::NominalSchedule& nominal) {
  std::vector<calib::SpinWindow> out;
  const std::int64_t dt = nominal.dt_ns;
  const auto steps = [&](double s) {
    return static_cast<std::int64_t>(std::llround(s * 1e9 / static_cast<double>(dt)));
  };
  for (std::size_t pose = 0; pose < nominal.poses.size(); ++pose) {
    std::int64_t begin = nominal.poses[pose].dwell_end_ns / dt + 1;
    for (std::size_t k = 0; k < spec.spins.size(); ++k) {
      const sim::SpinSegment& sp = spec.spins[k];
      if (sp.after_pose != pose) continue;
      const std::int64_t ramp = steps(sp.ramp_s), hold = steps(sp.duration_s);
      calib::SpinWindow w;
      w.axis_B = sp.axis_B.normalized();
      w.rate_radps = sp.rate_radps;
      w.start_ns = begin * dt;
      w.steady_start_ns = (begin + ramp) * dt;
      w.steady_end_ns = (begin + ramp + hold - 1) * dt;
      w.end_ns = (begin + 2 * ramp + hold - 1) * dt;
      w.up_B = nominal.poses[pose].up_B;
      w.label = "schedule.spins[" + std::to_string(k) + "]";
      out.push_back(w);
      begin += 2 * ramp + hold;
    }
  }
  return out;
}

}  // namespace accelbench::study
