#include "accelbench/study/engine/registry.hpp"

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"

namespace accelbench::study {

calib::CalibInput make_calib_input(const TrialContext& ctx, bool known_poses) {
  calib::CalibInput in;
  in.intervals = ctx.intervals;
  in.gravity_mps2 = ctx.gravity_mps2;
  in.pose_sd_rad = ctx.pose_sd_rad;
  in.poses = known_poses ? calib::observations(ctx.intervals, ctx.association, ctx.windows)
                         : calib::observations(ctx.intervals);
  return in;
}

calib::Estimate Estimator::run_trial(const TrialContext& ctx) const {
  return estimate(make_calib_input(ctx, known_poses()));
}

namespace {

class Builtin final : public Estimator {
 public:
  explicit Builtin(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  bool known_poses() const override { return name_ != "orientation_free"; }
  calib::Estimate estimate(const calib::CalibInput& input) const override { return calib::estimate(name_, input); }

 private:
  std::string name_;
};

}  // namespace

std::shared_ptr<const Estimator> builtin_estimator(const std::string& method) {
  const auto& known = calib::method_names();
  for (const auto& m : known)
    if (m == method) return std::make_shared<Builtin>(method);
  std::string list;
  for (const auto& m : known) list += (list.empty() ? "" : ", ") + m;
  throw Error("unknown method '" + method + "' (known: " + list + ", external:NAME, or a registered estimator)");
}

void Registry::add(std::shared_ptr<const Estimator> estimator) {
  if (!estimator) throw Error("Registry::add: null estimator");
  const std::string n = estimator->name();
  if (n.empty()) throw Error("Registry::add: estimator with an empty name");
  std::lock_guard lk(mutex_);
  estimators_[n] = std::move(estimator);
}

std::shared_ptr<const Estimator> Registry::find(const std::string& name) const {
  std::lock_guard lk(mutex_);
  const auto it = estimators_.find(name);
  return it == estimators_.end() ? nullptr : it->second;
}

std::vector<std::string> Registry::names() const {
  std::lock_guard lk(mutex_);
  std::vector<std::string> n;
  for (const auto& [k, v] : estimators_) n.push_back(k);
  return n;
}

Registry& Registry::global() {
  static Registry r;
  return r;
}

std::shared_ptr<const Estimator> resolve_estimator(const std::string& name, const Registry* registry,
                                                   const std::vector<std::pair<std::string, std::string>>& external,
                                                   double external_timeout_s) {
  if (registry)
    if (auto e = registry->find(name)) return e;
  if (auto e = Registry::global().find(name)) return e;
  if (name.rfind("external:", 0) == 0) {
    const std::string short_name = name.substr(9);
    for (const auto& [n, cmd] : external)
      if (n == short_name || n == name) return make_external_estimator(name, cmd, external_timeout_s);
    std::string list;
    for (const auto& [n, cmd] : external) list += (list.empty() ? "" : ", ") + n;
    throw Error("method '" + name + "': no external estimator '" + short_name +
                "' in the scenario's calibration.external (" + (list.empty() ? "none defined" : "defined: " + list) +
                ")");
  }
  return builtin_estimator(name);
}

}  // namespace accelbench::study
