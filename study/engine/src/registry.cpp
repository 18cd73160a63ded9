#include "accelbench/study/engine/registry.hpp"

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"

namespace accelbench::study {

namespace {

class Builtin final : public Estimator {
 public:
  explicit Builtin(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  bool known_poses() const override { return calib::needs_known_poses(name_); }
  calib::Estimate estimate(const calib::CalibInput& input) const override {
    return calib::estimate(name_, input);
  }

 private:
  std::string name_;
};

}  // namespace

std::shared_ptr<const Estimator> builtin_estimator(const std::string& method) {
  const auto& known = calib::extended_method_names();  // the opt-in methods too, by name
  for (const auto& m : known)
    if (m == method) return std::make_shared<Builtin>(method);
  std::string list;
  for (const auto& m : known) list += (list.empty() ? "" : ", ") + m;
  throw Error("unknown method '" + method + "' (known: " + list +
              ", external:NAME, or a registered estimator)");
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
                                                   const std::vector<ExternalEstimatorSpec>& external,
                                                   double external_timeout_s) {
  if (registry)
    if (auto e = registry->find(name)) return e;
  if (auto e = Registry::global().find(name)) return e;
  if (auto e = external_estimator_for(name, external, external_timeout_s)) return e;
  return builtin_estimator(name);
}

}  // namespace accelbench::study
