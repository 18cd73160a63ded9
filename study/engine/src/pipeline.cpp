#include "accelbench/study/engine/pipeline.hpp"

#include <algorithm>
#include <exception>
#include <limits>
#include <sstream>

namespace accelbench::study {

PipelineConfig pipeline_config(const Scenario& s) {
  PipelineConfig c;
  c.methods = s.calibration.methods;
  c.detector = s.calibration.detector;
  c.gravity_mps2 = s.rig.gravity_mps2;
  c.pose_sd_rad = s.schedule.positioning_error_deg_rms * units::kDegToRad;
  return c;
}

const MethodOutcome* PipelineResult::find(const std::string& method) const {
  for (const auto& o : outcomes)
    if (o.method == method) return &o;
  return nullptr;
}

namespace {

bool needs_no_poses(const std::string& method) { return method == "orientation_free"; }

/// A timestamp gap longer than a dwell that covers (part of) a pose's window: that pose was
/// not recorded, so the association of intervals with poses cannot be trusted.
std::string gap_failure(const model::Readings& r, const std::vector<calib::NominalWindow>& windows) {
  std::int64_t dwell_ns = std::numeric_limits<std::int64_t>::max();
  for (const auto& w : windows)
    if (w.end_ns > w.start_ns) dwell_ns = std::min(dwell_ns, w.end_ns - w.start_ns);
  if (dwell_ns == std::numeric_limits<std::int64_t>::max()) return "";
  for (std::size_t j = 1; j < r.t_ns.size(); ++j) {
    const std::int64_t a = r.t_ns[j - 1], b = r.t_ns[j];
    if (static_cast<double>(b) - static_cast<double>(a) <= static_cast<double>(dwell_ns)) continue;
    for (std::size_t k = 0; k < windows.size(); ++k) {
      const auto& w = windows[k];
      if (w.start_ns < b && w.end_ns > a) {
        std::ostringstream os;
        os << "readings: a timestamp gap of " << (static_cast<double>(b) - static_cast<double>(a)) * 1e-9
           << " s between samples " << j - 1 << " and " << j << " (t = " << a * 1e-9 << " s to " << b * 1e-9
           << " s), longer than a dwell (" << dwell_ns * 1e-9 << " s): pose " << k << " (dwell "
           << w.start_ns * 1e-9 << " s to " << w.end_ns * 1e-9 << " s) was not recorded";
        return os.str();
      }
    }
  }
  return "";
}

/// Inputs shared by the methods: one with nominal directions (when known), one without.
struct Inputs {
  calib::CalibInput with_poses;
  calib::CalibInput without_poses;
  bool have_poses = false;
  const calib::CalibInput& for_method(const std::string& m) const {
    return (needs_no_poses(m) || !have_poses) ? without_poses : with_poses;
  }
};

void base(calib::CalibInput& in, const PipelineConfig& c) {
  in.gravity_mps2 = c.gravity_mps2;
  in.noise_from_residuals = c.noise_from_residuals;
  in.axis = c.two_point_axis;
  in.pose_sd_rad = c.pose_sd_rad;
}

void run_methods(const Inputs& inputs, const model::Readings* readings, const PipelineConfig& c,
                 PipelineResult& res) {
  std::vector<std::string> methods;
  for (const auto& m : c.methods) {
    if (m == "all") {
      for (const auto& b : calib::method_names())
        if (std::find(methods.begin(), methods.end(), b) == methods.end() &&
            calib::supports(b, inputs.for_method(b)))
          methods.push_back(b);
    } else if (std::find(methods.begin(), methods.end(), m) == methods.end()) {
      methods.push_back(m);
    }
  }
  res.outcomes.reserve(methods.size());
  for (const auto& m : methods) {
    MethodOutcome o;
    o.method = m;
    try {
      if (!res.detect_failure.empty()) {
        o.failure = "static-interval detection failed: " + res.detect_failure;
      } else if (m.rfind("external:", 0) == 0) {
        if (!c.external)
          o.failure = m + ": external estimators run only inside a study (accelbench run)";
        else
          o.estimate = c.external(m, inputs.for_method(m), readings);
      } else {
        o.estimate = calib::estimate(m, inputs.for_method(m));
      }
    } catch (const std::exception& e) {
      o.estimate.reset();
      o.failure = e.what();
    }
    res.outcomes.push_back(std::move(o));
  }
}

}  // namespace

PipelineResult run_pipeline(const model::Readings& readings, const std::vector<calib::NominalWindow>* windows,
                            const PipelineConfig& c) {
  PipelineResult res;
  Inputs in;
  base(in.with_poses, c);
  base(in.without_poses, c);
  try {
    res.intervals = calib::detect_static(readings, c.detector);
  } catch (const std::exception& e) {
    res.detect_failure = e.what();
  }
  if (res.detect_failure.empty()) {
    in.without_poses.intervals = res.intervals;
    in.without_poses.poses = calib::observations(res.intervals);
    if (windows && !windows->empty()) res.detect_failure = gap_failure(readings, *windows);
  }
  if (res.detect_failure.empty()) {
    if (windows && !windows->empty()) {
      res.association = calib::associate(res.intervals, *windows);
      in.with_poses.intervals = res.intervals;
      in.with_poses.poses = calib::observations(res.intervals, res.association, *windows);
      in.have_poses = true;
    }
  }
  run_methods(in, &readings, c, res);
  return res;
}

PipelineResult run_pipeline_table(const std::vector<calib::PoseObservation>& poses, const PipelineConfig& c) {
  PipelineResult res;
  Inputs in;
  base(in.with_poses, c);
  base(in.without_poses, c);
  in.with_poses.poses = poses;
  in.have_poses = std::all_of(poses.begin(), poses.end(),
                              [](const calib::PoseObservation& p) { return p.up_B.has_value(); });
  in.without_poses.poses = poses;
  for (auto& p : in.without_poses.poses) p.up_B.reset();
  run_methods(in, nullptr, c, res);
  return res;
}

}  // namespace accelbench::study
