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
// The interface (Estimator, TrialContext) is estimator.hpp; this file turns names into
// estimators and is the top of the estimator files: it knows the built-in calibrators and, in
// registry.cpp, external programs (external_estimator.hpp); neither of those knows it.
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "accelbench/study/engine/estimator.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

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
                                                   const std::vector<ExternalEstimatorSpec>& external,
                                                   double external_timeout_s);

}  // namespace accelbench::study
