#pragma once
// The commanded spin segments of a schedule on the trajectory's time axis (what the lever-arm
// estimators detect the steady spins in, calib/spin.hpp).
//
// sim::plan puts the spins after pose k right after that pose's dwell, one after another:
// begin = dwell_end + one physics step, spin-up ramp_s, duration_s at the rate, spin-down ramp_s
// (each rounded to whole physics steps as sim::plan does). The gravity direction during a spin is
// the pose's up_B (calib::spin_observations refuses a spin axis off it).
#include <vector>

#include "accelbench/calib/spin.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::study {

std::vector<calib::SpinWindow> spin_windows(const sim::ScheduleSpec& spec,
                                            const sim::NominalSchedule& nominal);

}  // namespace accelbench::study
