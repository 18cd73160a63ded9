#include "accelbench/study/engine/pipeline.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <new>
#include <sstream>

#include "accelbench/calib/noise.hpp"
#include "accelbench/model/text.hpp"
#include "accelbench/sim/rig.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/spin_windows.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

calib::NoiseOptions noise_options(const Scenario& s) {
  calib::NoiseOptions o;
  o.antialias = {s.sensor.acq.antialias_order, s.sensor.acq.antialias_bandwidth_hz, s.rig.physics_rate_hz};
  return o;
}

model::AntialiasFilter parse_antialias(std::string_view text) {
  const std::string shown = "--antialias '" + printable(text) + "'";
  const std::string form = ": expected ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ (e.g. 2,40,1000) or 0 (none)";
  if (text == "0") return {};
  std::vector<std::string> fields{std::string()};
  for (const char ch : text) {
    if (ch == ',')
      fields.emplace_back();
    else
      fields.back() += ch;
  }
  if (fields.size() != 3) throw Error(shown + ": " + std::to_string(fields.size()) + " field(s)" + form);
  const char* names[3] = {"ORDER", "BANDWIDTH_HZ", "PHYSICS_RATE_HZ"};
  double v[3];
  for (int k = 0; k < 3; ++k) {
    const std::string& f = fields[static_cast<std::size_t>(k)];
    char* end = nullptr;
    v[k] = f.empty() || std::isspace(static_cast<unsigned char>(f[0])) ? std::nan("")
                                                                       : std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v[k]))
      throw Error(shown + ": " + names[k] + " '" + printable(f) + "' is not a finite number" + form);
  }
  if (!(v[0] == 1.0 || v[0] == 2.0))
    throw Error(shown + ": ORDER " + model::num(v[0]) +
                ": expected 1 or 2 (Butterworth), or 0 alone for none");
  model::AntialiasFilter f{static_cast<int>(v[0]), v[1], v[2]};
  if (!(f.physics_rate_hz > 0.0))
    throw Error(shown + ": PHYSICS_RATE_HZ " + model::num(f.physics_rate_hz) + ": expected > 0");
  if (!(f.bandwidth_hz > 0.0) || !(f.bandwidth_hz < f.physics_rate_hz / 2))
    throw Error(shown + ": BANDWIDTH_HZ " + model::num(f.bandwidth_hz) + ": expected > 0 and below half of " +
                "PHYSICS_RATE_HZ (" + model::num(f.physics_rate_hz) + ")");
  return f;
}

PipelineConfig pipeline_config(const Scenario& s) {
  PipelineConfig c;
  c.methods = s.calibration.methods;
  c.detector = s.calibration.detector;
  c.gravity_mps2 = s.rig.gravity_mps2;
  c.pose_sd_rad = s.schedule.positioning_error_deg_rms * units::kDegToRad;
  if (!s.schedule.spins.empty()) c.spins = spin_windows(s.schedule, sim::plan(s.rig, s.schedule, s.seed));
  c.theta0_c = s.calibration.theta0_c.value_or(s.sensor.det.theta0_c);
  c.thermal_quadratic = s.calibration.thermal_quadratic;
  c.noise_terms = s.calibration.noise_terms;
  c.noise = noise_options(s);
  c.tumble_asymmetry = s.calibration.tumble_asymmetry;
  c.noise_model = s.sensor;
  return c;
}

std::vector<std::string> study_methods(const Scenario& s, const std::vector<std::string>& names,
                                       const std::string& fidelity) {
  // Every study reports the noise coefficients as estimands too, unless the scenario opts out
  // or its means are drawn (no samples to read them from).
  const auto with_noise = [&](std::vector<std::string> out) {
    if (s.calibration.estimate_noise && fidelity != "means" &&
        std::find(out.begin(), out.end(), "noise") == out.end())
      out.push_back("noise");
    return out;
  };
  if (std::find(names.begin(), names.end(), "all") == names.end()) return with_noise(names);
  const sim::NominalSchedule nominal = sim::plan(s.rig, s.schedule, s.seed);
  calib::CalibInput in;
  in.gravity_mps2 = s.rig.gravity_mps2;
  in.pose_sd_rad = s.schedule.positioning_error_deg_rms * units::kDegToRad;
  for (const auto& p : nominal.poses) {
    calib::PoseObservation o;
    o.up_B = p.up_B;
    o.mean_mps2 = p.up_B * s.rig.gravity_mps2;
    o.samples = units::ns_to_s(p.dwell_end_ns - p.dwell_start_ns) * s.sensor.acq.sample_rate_hz;
    in.poses.push_back(o);
  }
  std::vector<std::string> out;
  const auto add = [&](const std::string& m) {
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  };
  for (const auto& n : names) {
    if (n != "all") {
      add(n);
      continue;
    }
    bool any = false;
    for (const auto& m : calib::method_names())
      if (calib::supports(m, in)) add(m), any = true;
    if (!any)
      throw Error(s.source_file + ": method 'all': no calibration method supports the schedule's " +
                  std::to_string(nominal.poses.size()) + " poses");
  }
  return with_noise(out);
}

const MethodOutcome* PipelineResult::find(const std::string& method) const {
  for (const auto& o : outcomes)
    if (o.method == method) return &o;
  return nullptr;
}

namespace {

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

/// Inputs shared by the methods: one with nominal directions (when known), one without, and
/// for faces one with each face's repeats pooled (the closed forms).
struct Inputs {
  using Ptr = std::shared_ptr<calib::CalibInput>;
  Ptr with_poses = std::make_shared<calib::CalibInput>();
  Ptr without_poses = std::make_shared<calib::CalibInput>();
  Ptr pooled;                ///< faces only
  std::string spin_failure;  ///< why the spin segments could not be measured (the spin methods fail)
  std::vector<std::size_t> interval_of_pose_with, interval_of_pose_without;
  bool have_poses = false;
  bool closed_form(const std::string& m) const { return m == "two_point" || m == "planar_four"; }
  const Ptr& for_method(const std::string& m) const {
    if (!calib::needs_known_poses(m) || !have_poses) return without_poses;
    return pooled && closed_form(m) ? pooled : with_poses;
  }
  const std::vector<std::size_t>& interval_of_pose(const std::string& m) const {
    static const std::vector<std::size_t> none;
    const Ptr& p = for_method(m);
    return p == without_poses ? interval_of_pose_without : p == with_poses ? interval_of_pose_with : none;
  }
};

// --schedule faces: the intervals (or a table's poses) matched to the six faces, far ones left
// out and listed in faces.unassigned, never silently; the repeats of a face pooled for the
// closed-form methods. A failure fails the known-pose methods with its reason; the rest stands.
template <class Source>
void use_faces(const Source& source, Inputs& in, PipelineResult& res) {
  try {
    calib::FaceOptions fo;
    fo.drop_far = true;
    res.faces = calib::assign_faces(source, fo);
    in.with_poses->poses = res.faces->poses;
    in.interval_of_pose_with = res.faces->interval_of_pose;
    in.pooled = std::make_shared<calib::CalibInput>(*in.with_poses);
    in.pooled->poses = calib::merge_repeats(*res.faces);
    in.have_poses = true;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    res.faces_failure = e.what();
    in.have_poses = false;
  }
}

bool is_spin_method(const std::string& m) { return m.rfind("spin_", 0) == 0; }

bool is_gls_method(const std::string& m) { return m == "known_pose_gls" || m == "orientation_free_gls"; }

// The noise model of the GLS methods: the config's, else the record's own noise estimate.
model::SensorParams gls_noise_model(const PipelineConfig& c, const calib::CalibInput& without_poses,
                                    double sample_rate_hz, std::string* source) {
  model::SensorParams p;
  if (c.noise_model) {
    p = *c.noise_model;
    *source = "noise model: the scenario's sensor noise";
  } else {
    *source = "noise model: the record's own noise estimate (the noise method on the initial rest):";
    if (!without_poses.noise_statistics)
      throw Error(
          "no noise model: give a scenario (--schedule SCENARIO.yaml, its sensor.noise) or readings "
          "with an initial rest for the noise method");
    const calib::Estimate n = calib::noise_estimate(*without_poses.noise_statistics);
    for (std::size_t j = 0; j < n.names.size(); ++j) {
      const std::string& name = n.names[j];
      const double v = n.values(static_cast<Eigen::Index>(j));
      const int i = name.back() - 'x';
      if (i < 0 || i > 2) continue;
      if (name.rfind("N_", 0) == 0) p.noise.noise_density_mps2_rthz(i) = v;
      if (name.rfind("B_", 0) == 0) p.noise.bias_instability_mps2(i) = v;
      if (name.rfind("tau_", 0) == 0) p.noise.bias_instability_tau_s(i) = v;
      if (name.rfind("K_", 0) == 0) p.noise.random_walk_mps3_rthz(i) = v;
      if (name.rfind("N_", 0) == 0 || name.rfind("B_", 0) == 0 || name.rfind("tau_", 0) == 0 ||
          name.rfind("K_", 0) == 0)
        *source += " " + name;
    }
    *source += " (a term it does not show is taken as absent)";
    p.acq.antialias_order = c.noise.antialias.order;
    p.acq.antialias_bandwidth_hz = c.noise.antialias.bandwidth_hz;
  }
  p.acq.sample_rate_hz = sample_rate_hz;
  return p;
}

// The GLS methods' input: the method's input with the noise model's covariance of its means.
std::shared_ptr<const calib::CalibInput> with_mean_covariance(const Inputs& inputs, const std::string& m,
                                                              const model::Readings* readings,
                                                              const PipelineResult& res,
                                                              const PipelineConfig& c, std::string* note) {
  auto in = std::make_shared<calib::CalibInput>(*inputs.for_method(m));
  const double fs =
      readings ? readings->sample_rate_hz : (c.noise_model ? c.noise_model->acq.sample_rate_hz : 0.0);
  std::string source;
  const model::SensorParams p = gls_noise_model(c, *inputs.without_poses, fs, &source);
  *note = source;
  const std::vector<std::size_t>& iv_of = inputs.interval_of_pose(m);
  std::vector<CrlbInterval> ivs;
  for (std::size_t k = 0; k < in->poses.size(); ++k) {
    const calib::PoseObservation& o = in->poses[k];
    CrlbInterval v;
    v.f_B_mps2 = o.mean_mps2;  // the sensitive-axis input of the white noise's scaling, near enough
    v.samples = o.samples;
    v.sigma_mps2 = white_noise_sigma(p, o.mean_mps2, o.temperature_c.value_or(p.det.theta0_c));
    if (k < iv_of.size() && iv_of[k] < res.intervals.size()) {
      const calib::StaticInterval& s = res.intervals[iv_of[k]];
      v.start_s = static_cast<double>(s.begin) / fs;
      v.end_s = static_cast<double>(s.end - 1) / fs;
    }
    ivs.push_back(v);
  }
  in->mean_covariance = interval_mean_covariance(p, ivs, c.noise.antialias.physics_rate_hz);
  return in;
}

// The steady spins, measured only when a spin method runs (a schedule whose spins do not suit
// the estimators must not touch the other methods).
void use_spins(const model::Readings& readings, const PipelineConfig& c, Inputs& in) {
  if (std::none_of(c.methods.begin(), c.methods.end(), is_spin_method)) return;
  if (c.spins.empty()) {
    in.spin_failure = "the schedule has no spins (schedule.spins, or --schedule SCENARIO.yaml)";
    return;
  }
  try {
    in.with_poses->spins = calib::spin_observations(readings, c.spins, c.detector.trim_s);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    in.spin_failure = e.what();
  }
}

void base(calib::CalibInput& in, const PipelineConfig& c) {
  in.gravity_mps2 = c.gravity_mps2;
  in.noise_from_residuals = c.noise_from_residuals;
  in.axis = c.two_point_axis;
  in.pose_sd_rad = c.pose_sd_rad;
  in.robust_loss = c.robust_loss;
  in.robust_scale_sigma = c.robust_scale_sigma;
  in.exclude_flagged = c.exclude_flagged;
  in.diagnostics = c.diagnostics;
  in.theta0_c = c.theta0_c;
  in.thermal_quadratic = c.thermal_quadratic;
  in.noise_terms = c.noise_terms;
  in.tumble_asymmetry = c.tumble_asymmetry;
}

void run_methods(const Inputs& inputs, const model::Readings* readings, const PipelineConfig& c,
                 PipelineResult& res) {
  std::vector<std::string> methods;
  for (const auto& m : c.methods) {
    if (m == "all") {
      for (const auto& b : calib::method_names())
        if (std::find(methods.begin(), methods.end(), b) == methods.end() &&
            calib::supports(b, *inputs.for_method(b)))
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
      } else if (!res.faces_failure.empty() && calib::needs_known_poses(m)) {
        o.failure = "faces not assigned: " + res.faces_failure;
      } else if (is_spin_method(m) && !inputs.spin_failure.empty()) {
        o.failure = "spin segments: " + inputs.spin_failure;
      } else if (m.rfind("external:", 0) == 0) {
        if (!c.external)
          o.failure = m + ": external estimators run only inside a study (accelbench run)";
        else
          o.estimate = c.external(m, *inputs.for_method(m), readings);
      } else if (is_gls_method(m)) {
        std::string note;
        o.input = with_mean_covariance(inputs, m, readings, res, c, &note);
        o.estimate = calib::estimate(m, *o.input);
        o.estimate->notes.push_back(note);
      } else {
        o.estimate = calib::estimate(m, *inputs.for_method(m));
      }
      if (!o.input) o.input = inputs.for_method(m);
      o.interval_of_pose = inputs.interval_of_pose(m);
    } catch (const std::bad_alloc&) {
      throw;  // out of memory is the run's failure, not the method's
    } catch (const std::exception& e) {
      o.estimate.reset();
      o.failure = e.what();
    }
    res.outcomes.push_back(std::move(o));
  }
}

}  // namespace

namespace {

// Everything after detection: the inputs of the methods from the intervals (and the record, when
// there is one: the gap check, the noise method and the spins read it), then the methods.
void run_on_intervals(PipelineResult& res, const model::Readings* readings,
                      const std::vector<calib::NominalWindow>* windows, const PipelineConfig& c) {
  Inputs in;
  base(*in.with_poses, c);
  base(*in.without_poses, c);
  if (res.detect_failure.empty()) {
    in.without_poses->intervals = res.intervals;
    in.without_poses->poses = calib::observations(res.intervals);
    for (std::size_t i = 0; i < res.intervals.size(); ++i) in.interval_of_pose_without.push_back(i);
    if (readings && windows && !windows->empty()) res.detect_failure = gap_failure(*readings, *windows);
    // The noise method reads the samples themselves, once: only when it is asked for.
    // The GLS methods without a noise model read the record's own noise estimate.
    const bool gls_own_noise =
        !c.noise_model && std::any_of(c.methods.begin(), c.methods.end(), is_gls_method);
    if (readings &&
        (gls_own_noise || std::find(c.methods.begin(), c.methods.end(), "noise") != c.methods.end()))
      in.without_poses->noise_statistics = std::make_shared<const calib::NoiseStatistics>(
          calib::noise_statistics(*readings, res.intervals, c.noise));
  }
  if (res.detect_failure.empty()) {
    if (c.faces) {
      in.with_poses->intervals = res.intervals;
      use_faces(res.intervals, in, res);
    } else if (windows && !windows->empty()) {
      res.association = calib::associate(res.intervals, *windows);
      in.with_poses->intervals = res.intervals;
      in.with_poses->poses = calib::observations(res.intervals, res.association, *windows);
      for (std::size_t p = 0; p < windows->size() && p < res.association.interval_of_pose.size(); ++p)
        if (res.association.interval_of_pose[p] >= 0)
          in.interval_of_pose_with.push_back(static_cast<std::size_t>(res.association.interval_of_pose[p]));
      in.have_poses = true;
      if (readings) use_spins(*readings, c, in);
    }
  }
  run_methods(in, readings, c, res);
}

}  // namespace

PipelineResult run_pipeline(const model::Readings& readings, const std::vector<calib::NominalWindow>* windows,
                            const PipelineConfig& c) {
  PipelineResult res;
  try {
    res.intervals = calib::detect_static(readings, c.detector);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    res.detect_failure = e.what();
  }
  run_on_intervals(res, &readings, windows, c);
  return res;
}

PipelineResult run_pipeline_intervals(std::vector<calib::StaticInterval> intervals,
                                      const std::vector<calib::NominalWindow>* windows,
                                      const PipelineConfig& c) {
  PipelineResult res;
  res.intervals = std::move(intervals);
  run_on_intervals(res, nullptr, windows, c);
  return res;
}

PipelineResult run_pipeline_table(const std::vector<calib::PoseObservation>& poses, const PipelineConfig& c) {
  PipelineResult res;
  Inputs in;
  base(*in.with_poses, c);
  base(*in.without_poses, c);
  in.with_poses->poses = poses;
  in.have_poses = std::all_of(poses.begin(), poses.end(),
                              [](const calib::PoseObservation& p) { return p.up_B.has_value(); });
  if (c.faces) {
    use_faces(poses, in, res);
  }
  in.without_poses->poses = poses;
  for (auto& p : in.without_poses->poses) p.up_B.reset();
  run_methods(in, nullptr, c, res);
  return res;
}

}  // namespace accelbench::study
