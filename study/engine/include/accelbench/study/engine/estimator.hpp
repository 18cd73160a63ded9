#pragma once
// What an estimator is to a study: one trial's context in, a calib::Estimate out.
//
// The bottom of the estimator headers; the includes run one way:
//   estimator.hpp           the interface (this file)
//   external_estimator.hpp  programs run per trial, an Estimator (includes this file only)
//   registry.hpp            names → estimators: registered ones, external:NAME, the built-in
//                           calibrators (includes this file; registry.cpp includes
//                           external_estimator.hpp, never the other way round)
//
// An estimator is shared by every worker thread: estimate() and run_trial() must be const and
// thread-safe. Its parameters are compared with the truth by the truth family that claims the
// estimate (engine/truth.hpp): e.g. M00..M22, b0..b2 (12-parameter linear model) and gain0..2,
// angle_xy, angle_xz, angle_yz, b0..b2 (intrinsic set); an estimate no family claims is
// reported with its estimates and no error.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::study {

/// Everything one trial offers an estimator.
struct TrialContext {
  const model::Readings& readings;
  const std::vector<calib::StaticInterval>& intervals;  ///< detected in the readings
  const calib::Association& association;                ///< intervals ↔ nominal poses
  const std::vector<calib::NominalWindow>& windows;     ///< the nominal schedule
  const sim::NominalSchedule& nominal;
  double gravity_mps2;
  double pose_sd_rad;  ///< the schedule's positioning error
  std::uint64_t seed;
  std::uint64_t trial;
  std::string work_dir;  ///< scratch directory of the run
  /// The study's stop flag (set by SIGINT/SIGTERM): a program an estimator runs is stopped
  /// when it is set, and the estimator throws Interrupted (sys/progress.hpp). May be null.
  const std::atomic<bool>* stop = nullptr;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string name() const = 0;
  /// True: the input carries the nominal pose directions (intervals associated with poses).
  /// False: every detected interval, no directions (orientation-free methods).
  virtual bool known_poses() const { return true; }
  /// Which Cramér–Rao bound its results are compared with: the known-pose one (true) or the
  /// one with unknown poses (false). Default: known_poses().
  virtual bool bound_with_known_poses(bool intrinsic_set) const {
    (void)intrinsic_set;
    return known_poses();
  }
  virtual calib::Estimate estimate(const calib::CalibInput& input) const = 0;
  /// One trial. The default builds a CalibInput from the context and calls estimate();
  /// external programs override it to use the readings themselves.
  virtual calib::Estimate run_trial(const TrialContext& ctx) const;
};

/// The CalibInput the default run_trial builds.
calib::CalibInput make_calib_input(const TrialContext& ctx, bool known_poses);

}  // namespace accelbench::study
