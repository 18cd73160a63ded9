#pragma once
// Estimators a study can run: the built-in calibrators, external programs, and any C++
// estimator object a user registers.
//
//   struct Mine : accelbench::study::Estimator {
//     std::string name() const override { return "mine"; }
//     bool known_poses() const override { return true; }
//     calib::Estimate estimate(const calib::CalibInput& in) const override { ... }
//   };
//   study::Registry reg;                       // or study::Registry::global()
//   reg.add(std::make_shared<Mine>());
//   study::RunOptions opt; opt.methods = {"known_pose", "mine"}; opt.registry = &reg;
//   study::run_study(scenario, opt);
//
// An estimator is shared by every worker thread: estimate() must be const and thread-safe.
// Its parameters are compared with the truth by name: M00..M22, b0..b2 (12-parameter linear
// model) and gain0..2, angle_xy, angle_xz, angle_yz, b0..b2 (intrinsic set); other names are
// reported with their estimates and no error.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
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
  const std::vector<calib::StaticInterval>& intervals;   ///< detected in the readings
  const calib::Association& association;                 ///< intervals ↔ nominal poses
  const std::vector<calib::NominalWindow>& windows;      ///< the nominal schedule
  const sim::NominalSchedule& nominal;
  double gravity_mps2;
  double pose_sd_rad;                                    ///< the schedule's positioning error
  std::uint64_t seed;
  std::uint64_t trial;
  std::string work_dir;                                  ///< scratch directory of the run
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

/// A built-in calibrator (calib::estimate) by name; throws Error for an unknown name.
std::shared_ptr<const Estimator> builtin_estimator(const std::string& method);

class Registry {
 public:
  /// Adds (or replaces, by name) an estimator. Registered names win over built-in ones.
  void add(std::shared_ptr<const Estimator> estimator);
  /// nullptr when not registered.
  std::shared_ptr<const Estimator> find(const std::string& name) const;
  std::vector<std::string> names() const;
  /// The process-wide registry the command line uses.
  static Registry& global();

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const Estimator>> estimators_;
};

/// Resolves a method name: the registry (if given) first, then "external:NAME" from the
/// scenario's calibration.external list, then the built-in calibrators.
std::shared_ptr<const Estimator> resolve_estimator(const std::string& name, const Registry* registry,
                                                   const std::vector<std::pair<std::string, std::string>>& external,
                                                   double external_timeout_s);

}  // namespace accelbench::study
