#include "accelbench/study/engine/montecarlo.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <map>
#include <mutex>
#include <new>
#include <thread>

#include "accelbench/calib/apply.hpp"
#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/inverse.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/sim/rig.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/means_level.hpp"
#include "accelbench/study/engine/memory_estimate.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/engine/truth.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/plot/study_plots.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------------
// The ordered reduction: workers take trial indices in increasing order from a counter and
// park results in a window; whichever worker finds the next result in line ready commits it
// and every consecutive one after it, one committer at a time. No thread exists only to commit
// (on two cores a third, waking per trial, costs a context switch per trial). The workers are
// threads of their own even for one: glibc trims and regrows the main thread's heap around each
// trial's few-hundred-kB records (a page fault per 4 kB, a third of a one-thread study's time),
// the other threads' heaps keep them. Because indices are taken in order, the set of started
// trials is always a prefix, so when a stop is asked for and the workers have finished what
// they took, the committed set is a prefix too.

std::uint64_t run_ordered(std::uint64_t begin, std::uint64_t end, int threads,
                          const std::function<TrialResult(std::uint64_t)>& trial,
                          const std::function<void(TrialResult&&)>& commit, const std::atomic<bool>* stop) {
  if (end <= begin) return 0;
  const auto stopping = [&] { return stop && stop->load(std::memory_order_relaxed); };
  const int n_workers = std::max(1, threads);
  const std::uint64_t window = static_cast<std::uint64_t>(std::max(64, 32 * n_workers));
  std::mutex mu;  // guards everything below; commit() itself runs unlocked, by one thread at a time
  std::condition_variable cv_space;
  std::vector<std::optional<TrialResult>> slots(window);
  std::uint64_t next = begin, committed = begin;
  bool committing = false;
  bool halted = false;  // a trial was interrupted: nothing from it on is committed
  std::exception_ptr error;

  auto worker = [&] {
    std::unique_lock lk(mu);
    for (;;) {
      cv_space.wait(
          lk, [&] { return next >= end || stopping() || halted || next < committed + window || error; });
      if (next >= end || stopping() || halted || error) break;
      const std::uint64_t idx = next++;
      lk.unlock();
      std::optional<TrialResult> r;
      try {
        r = trial(idx);
        r->trial = idx;
      } catch (const Interrupted&) {
        // Its slot stays empty, so the committed trials stay a prefix ending before it.
        lk.lock();
        halted = true;
        break;
      } catch (...) {
        lk.lock();
        if (!error) error = std::current_exception();
        break;
      }
      lk.lock();
      slots[idx % window] = std::move(r);
      if (committing) continue;  // the committer will find it
      committing = true;
      while (!error && slots[committed % window].has_value()) {
        TrialResult ready = std::move(*slots[committed % window]);
        slots[committed % window].reset();
        lk.unlock();
        std::exception_ptr commit_error;
        try {
          commit(std::move(ready));
        } catch (...) {
          commit_error = std::current_exception();
        }
        lk.lock();
        if (commit_error && !error) error = commit_error;
        if (!commit_error) ++committed;
        cv_space.notify_all();
      }
      committing = false;
    }
    lk.unlock();
    cv_space.notify_all();
  };

  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n_workers));
  for (int i = 0; i < n_workers; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return committed - begin;
}

// ------------------------------------------------------------------------------------------

void check_fidelity(const std::string& fidelity, const std::string& command) {
  if (fidelity != "sample" && fidelity != "means")
    throw Error(command + ": --fidelity '" + printable(fidelity) + "': expected sample or means");
}

const std::vector<std::string>& summary_timing_keys() {
  static const std::vector<std::string> k = {"threads", "wall_s", "trials_per_second", "timing"};
  return k;
}

nlohmann::ordered_json without_timing(nlohmann::ordered_json s) {
  for (const auto& k : summary_timing_keys()) s.erase(k);
  return s;
}

namespace {

/// Shared, read-only state of a study.
struct Study {
  Scenario scenario;  // seed and trials resolved
  std::uint64_t seed = 1;
  std::uint64_t trials_total = 0;
  std::vector<std::string> method_names;
  std::vector<std::shared_ptr<const Estimator>> estimators;
  std::vector<bool> builtin;  // run through study::run_pipeline (the path `calibrate` takes)
  PipelineConfig pipeline;    // its methods: the built-in ones
  StudyTruth truth;           // simulated once (engine/trial.hpp)
  std::vector<calib::NominalWindow> windows;
  std::vector<Vec3> f_prefix;                            // f_prefix[i] = Σ_{j<i} f_B[j]
  std::vector<std::vector<std::string>> method_caveats;  // per method_names entry
  std::string work_dir;
  const std::atomic<bool>* stop = nullptr;
  double pose_sd_rad = 0.0;
  std::string fidelity = "sample";
  std::optional<MeansLevel> means;  // --fidelity means: the fixed intervals
};

/// The truth mean specific force over [start_ns, end_ns] (inclusive sample stamps).
Vec3 truth_mean_f(const Study& s, std::int64_t start_ns, std::int64_t end_ns) {
  const auto& m = s.truth.sim.truth.motion;
  const auto n = static_cast<std::int64_t>(m.size());
  auto idx = [&](std::int64_t t) {
    const std::int64_t i = (t - m.t0_ns + m.dt_ns / 2) / m.dt_ns;
    return std::clamp<std::int64_t>(i, 0, n - 1);
  };
  const std::int64_t i0 = idx(start_ns), i1 = idx(end_ns) + 1;
  return (s.f_prefix[static_cast<std::size_t>(i1)] - s.f_prefix[static_cast<std::size_t>(i0)]) /
         static_cast<double>(i1 - i0);
}

/// The truth side of every detected interval of a trial.
std::vector<TruthInterval> truth_intervals(const Study& s, const TrialTruth& truth,
                                           const std::vector<calib::StaticInterval>& intervals,
                                           const calib::Association& assoc) {
  std::vector<TruthInterval> out;
  out.reserve(intervals.size());
  for (const auto& iv : intervals)
    out.push_back(truth_interval(iv, truth_mean_f(s, iv.start_ns, iv.end_ns), truth.params,
                                 interval_temperature_c(iv, s.scenario)));
  for (std::size_t p = 0; p < assoc.interval_of_pose.size(); ++p) {
    const int k = assoc.interval_of_pose[p];
    if (k >= 0) out[static_cast<std::size_t>(k)].pose = static_cast<int>(p);
  }
  return out;
}

MethodResult compare(const calib::Estimate& e, const Estimator& est, const TruthContext& ctx) {
  MethodResult m;
  m.method = est.name();
  m.ok = true;
  const bool have_cov = e.covariance.rows() == static_cast<Eigen::Index>(e.names.size()) &&
                        e.covariance.cols() == static_cast<Eigen::Index>(e.names.size());
  std::optional<TruthAndBound> tb;
  if (const TruthFamily* family = family_for(m.method, e))
    tb = family->evaluate(m.method, e, est.bound_with_known_poses(is_intrinsic_set(e.names)), ctx);
  std::vector<int> err_idx;
  for (std::size_t i = 0; i < e.names.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    ParamResult p;
    p.name = e.names[i];
    p.estimate = ii < e.values.size() ? e.values[ii] : kNaN;
    if (have_cov) {
      const double v = e.covariance(ii, ii);
      p.std_error = v >= 0 ? std::sqrt(v) : kNaN;
    }
    if (tb && ii < tb->truth.size() && !std::isnan(tb->truth[ii])) {
      p.truth = tb->truth[ii];
      p.error = p.estimate - p.truth;
      if (std::isfinite(p.error)) err_idx.push_back(static_cast<int>(i));
      if (tb->bound && ii < tb->bound->rows()) {
        const double v = (*tb->bound)(ii, ii);
        p.crlb_sd = v >= 0 ? std::sqrt(v) : kNaN;
      }
    }
    m.params.push_back(std::move(p));
  }
  if (have_cov && !err_idx.empty()) {
    const auto n = static_cast<Eigen::Index>(err_idx.size());
    Eigen::MatrixXd C(n, n);
    Eigen::VectorXd d(n);
    for (Eigen::Index a = 0; a < n; ++a) {
      d[a] = m.params[static_cast<std::size_t>(err_idx[static_cast<std::size_t>(a)])].error;
      for (Eigen::Index b = 0; b < n; ++b)
        C(a, b) = e.covariance(err_idx[static_cast<std::size_t>(a)], err_idx[static_cast<std::size_t>(b)]);
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(C);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && (ldlt.vectorD().array() > 0).all())
      m.nees = d.dot(ldlt.solve(d));
  }
  return m;
}

/// Tilt error per pose, before and after each known-pose method's correction (first trial).
struct TiltRow {
  int pose = 0;
  double before_deg = kNaN;
  std::vector<double> after_deg;  // per estimator (NaN where none)
};

double angle_deg(const Vec3& a, const Vec3& b) { return model::tilt_error_rad(a, b) * units::kRadToDeg; }

TrialResult run_trial(const Study& s, std::uint64_t t, std::vector<TiltRow>* tilt) {
  TrialResult out;
  out.trial = t;
  const auto fail_all = [&](const std::string& reason) {
    for (const auto& n : s.method_names) {
      MethodResult m;
      m.method = n;
      m.reason = reason;
      out.methods.push_back(std::move(m));
    }
  };
  TrialTruth truth;
  model::Readings readings;
  std::vector<calib::StaticInterval> intervals;
  calib::Association assoc;
  try {
    TrialData data = s.means ? draw_trial(s.scenario, t) : simulate_trial(s.scenario, s.truth, t);
    if (s.means) {
      data.readings.sample_rate_hz = s.means->sample_rate_hz;  // what the bounds read of the record
      intervals = draw_interval_means(*s.means, data.params, data.turn_on_bias_mps2, data.key);
    }
    truth.params = std::move(data.params);
    truth.turn_on_bias_mps2 = data.turn_on_bias_mps2;
    truth.linear = model::linear_part(truth.params.det);
    truth.linear.b_mps2 += data.turn_on_bias_mps2;
    truth.linear_vec = model::to_vector(truth.linear);
    truth.intrinsic_vec = model::intrinsic_of(truth.linear).vector();
    readings = std::move(data.readings);
  } catch (const std::bad_alloc&) {
    throw;  // out of memory is not a property of the trial: the run stops
  } catch (const std::exception& e) {
    fail_all(std::string("readings: ") + e.what());
    return out;
  }
  std::optional<PipelineResult> piped;
  try {
    if (s.means) {
      piped = run_pipeline_intervals(std::move(intervals), &s.windows, s.pipeline);
      if (!piped->detect_failure.empty()) throw Error(piped->detect_failure);
      intervals = piped->intervals;
      assoc = piped->association;
    } else if (!s.pipeline.methods.empty()) {
      piped = run_pipeline(readings, &s.windows, s.pipeline);
      if (!piped->detect_failure.empty()) throw Error(piped->detect_failure);
      intervals = piped->intervals;
      assoc = piped->association;
    } else {
      intervals = calib::detect_static(readings, s.scenario.calibration.detector);
      assoc = calib::associate(intervals, s.windows);
    }
  } catch (const std::bad_alloc&) {
    throw;  // out of memory is not a property of the trial: the run stops
  } catch (const std::exception& e) {
    fail_all(std::string("detection: ") + e.what());
    return out;
  }
  const std::vector<TruthInterval> truth_ivs = truth_intervals(s, truth, intervals, assoc);
  std::map<std::string, std::optional<Eigen::MatrixXd>> bound_cache;
  const TruthContext truth_ctx{s.scenario,
                               truth,
                               readings,
                               truth_ivs,
                               assoc.interval_of_pose,
                               s.truth.sim.truth.motion,
                               s.truth.sim.nominal,
                               s.scenario.rig.gravity_mps2,
                               bound_cache};
  const TrialContext ctx{readings,
                         intervals,
                         assoc,
                         s.windows,
                         s.truth.sim.nominal,
                         s.scenario.rig.gravity_mps2,
                         s.pose_sd_rad,
                         s.seed,
                         t,
                         s.work_dir,
                         s.stop};
  if (tilt) {
    for (std::size_t p = 0; p < assoc.interval_of_pose.size(); ++p) {
      const int k = assoc.interval_of_pose[p];
      if (k < 0) continue;
      const auto& iv = intervals[static_cast<std::size_t>(k)];
      TiltRow row;
      row.pose = static_cast<int>(p);
      row.before_deg = angle_deg(iv.mean_mps2, truth_mean_f(s, iv.start_ns, iv.end_ns));
      row.after_deg.assign(s.estimators.size(), kNaN);
      tilt->push_back(row);
    }
  }
  for (std::size_t mi = 0; mi < s.estimators.size(); ++mi) {
    const auto& est = *s.estimators[mi];
    try {
      calib::Estimate e;
      if (s.builtin[mi]) {
        const MethodOutcome* o = piped ? piped->find(est.name()) : nullptr;
        if (!o) throw Error("the pipeline did not run this method");
        if (!o->ok()) throw Error(o->failure);
        e = *o->estimate;
      } else {
        e = est.run_trial(ctx);
      }
      if (e.values.size() != static_cast<Eigen::Index>(e.names.size()))
        throw Error(fmt::format("estimate has {} names but {} values", e.names.size(), e.values.size()));
      out.methods.push_back(compare(e, est, truth_ctx));
      if (tilt && e.linear && est.known_poses()) {
        for (auto& row : *tilt) {
          const auto& iv =
              intervals[static_cast<std::size_t>(assoc.interval_of_pose[static_cast<std::size_t>(row.pose)])];
          row.after_deg[mi] =
              angle_deg(e.linear->correct(iv.mean_mps2), truth_mean_f(s, iv.start_ns, iv.end_ns));
        }
      }
    } catch (const std::bad_alloc&) {
      throw;  // out of memory is not a property of the trial: the run stops
    } catch (const Interrupted&) {
      throw;  // not a failure of the method: the whole trial is dropped
    } catch (const std::exception& ex) {
      MethodResult m;
      m.method = est.name();
      m.reason = ex.what();
      out.methods.push_back(std::move(m));
    }
  }
  return out;
}

/// The study of a scenario as run_study sets it up: seed and trials resolved, methods resolved
/// and their caveats; every check of the options but the output directory's.
void prepare_study(Study& s, const Scenario& scenario_in, const RunOptions& opt) {
  s.scenario = scenario_in;
  s.seed = opt.seed.value_or(scenario_in.seed);
  s.scenario.seed = s.seed;
  const int trials = opt.trials.value_or(scenario_in.montecarlo.trials);
  check_trial_count(trials, "run: --trials");
  if (opt.shard.count > trials)
    throw Error(fmt::format("run: --shard {} of a study of {} trials: every shard needs at least one trial",
                            opt.shard.str(), trials));
  s.scenario.montecarlo.trials = trials;
  s.trials_total = static_cast<std::uint64_t>(trials);
  if (s.scenario.resolved.is_object()) {
    s.scenario.resolved["seed"] = s.seed;
    s.scenario.resolved["montecarlo"]["trials"] = trials;
  }
  const std::vector<std::string>& asked = opt.methods.empty() ? s.scenario.calibration.methods : opt.methods;
  check_fidelity(opt.fidelity, "run");
  s.fidelity = opt.fidelity;
  s.method_names = study_methods(s.scenario, asked, s.fidelity);
  if (s.fidelity == "means") {
    // The methods that read the samples have nothing to read (study_methods leaves out the noise
    // method every study adds); one asked for by name is refused.
    for (const auto& n : s.method_names)
      if (n == "noise" || n.rfind("spin_", 0) == 0 || n.rfind("external:", 0) == 0 ||
          (opt.registry && opt.registry->find(n)) || Registry::global().find(n) ||
          std::find(calib::extended_method_names().begin(), calib::extended_method_names().end(), n) ==
              calib::extended_method_names().end())
        throw Error("run: --fidelity means: method '" + printable(n) +
                    "' reads the samples (or is not a built-in calibrator of interval means); run it at "
                    "--fidelity sample");
  }
  if (s.method_names.empty()) throw Error("run: no calibration method configured");
  {
    // Consent before anything is written; a registered estimator of that name runs no program.
    std::vector<std::string> unregistered;
    for (const auto& n : s.method_names)
      if (!(opt.registry && opt.registry->find(n)) && !Registry::global().find(n)) unregistered.push_back(n);
    if (!unregistered.empty())
      require_external_consent(s.scenario.calibration, unregistered, opt.allow_external, "run");
  }
  for (const auto& n : s.method_names) {
    for (const auto& other : s.estimators)
      if (other->name() == n) throw Error("run: method '" + n + "' listed twice");
    s.estimators.push_back(resolve_estimator(n, opt.registry, s.scenario.calibration.external,
                                             s.scenario.calibration.external_timeout_s));
    const bool registered = (opt.registry && opt.registry->find(n)) || Registry::global().find(n);
    s.builtin.push_back(!registered && n.rfind("external:", 0) != 0);
  }
  s.pipeline = pipeline_config(s.scenario);
  s.pipeline.diagnostics = false;  // trials need the estimate alone (the checks cost as much as the fit)
  s.pipeline.methods.clear();
  for (std::size_t i = 0; i < s.estimators.size(); ++i)
    if (s.builtin[i]) s.pipeline.methods.push_back(s.method_names[i]);
  for (const auto& n : s.method_names) s.method_caveats.push_back(method_caveats(n, s.scenario));
  s.pose_sd_rad = s.scenario.schedule.positioning_error_deg_rms * units::kDegToRad;
}

/// The truth, simulated once and shared read-only by every trial (the schedule's motion is not
/// per-trial), and what the trials read of it.
void simulate_study_truth(Study& s) {
  s.truth = simulate_truth(s.scenario);
  const auto& f = s.truth.sim.truth.motion.f_B_mps2;
  s.f_prefix.resize(f.size() + 1);
  s.f_prefix[0].setZero();
  for (std::size_t i = 0; i < f.size(); ++i) s.f_prefix[i + 1] = s.f_prefix[i] + f[i];
  for (const auto& p : s.truth.sim.nominal.poses)
    s.windows.push_back({p.up_B, p.dwell_start_ns, p.dwell_end_ns});
  if (s.fidelity == "means")
    s.means = prepare_means_level(s.scenario, s.truth, s.pipeline.detector,
                                  [&s](std::int64_t a, std::int64_t b) { return truth_mean_f(s, a, b); });
}

}  // namespace

// ------------------------------------------------------------------------------------------

nlohmann::ordered_json predict_study(const Scenario& scenario, const std::vector<std::string>& methods,
                                     int trials, int threads) {
  if (trials < 1) throw Error(fmt::format("predict: {} trials; at least 1 is needed", trials));
  RunOptions opt;
  opt.trials = trials;
  opt.threads = threads;
  opt.methods = methods;
  Study s;
  prepare_study(s, scenario, opt);
  for (std::size_t i = 0; i < s.estimators.size(); ++i)
    if (!s.builtin[i])
      throw Error("predict: method '" + s.method_names[i] + "' is not a built-in calibrator");
  simulate_study_truth(s);
  SummaryAccumulator acc(s.method_names);
  run_ordered(
      0, static_cast<std::uint64_t>(trials), threads,
      [&](std::uint64_t t) { return run_trial(s, t, nullptr); }, [&](TrialResult&& r) { acc.add(r); },
      nullptr);
  return acc.methods_json();
}

RunResult run_study(const Scenario& scenario_in, const RunOptions& opt) {
  if (opt.out_dir.empty()) throw Error("run: no output directory (--out)");
  if (opt.threads < 1 || opt.threads > 1024)
    throw Error(fmt::format("run: --threads {} out of range 1..1024", opt.threads));
  Study s;
  prepare_study(s, scenario_in, opt);
  check_memory("run", study_memory_estimate(s.scenario, opt.threads), memory_limit(opt.max_memory));

  // Only now, every option checked, is out_dir touched.
  OutputDirOptions od;
  od.identity = nlohmann::json{
      {"scenario", s.scenario.resolved},
      {"methods", s.method_names},
      {"shard", opt.shard.str()},
      {"fidelity", opt.fidelity},
      {"version",
       version()}}.dump();
  od.force = opt.force;
  od.resume = opt.resume;
  const OutputDir out(opt.out_dir, run_outputs(), od);
  if (opt.on_locked) opt.on_locked(opt.out_dir);
  s.work_dir = (fs::path(opt.out_dir) / ".work").string();
  s.stop = opt.stop;

  const auto t_start = std::chrono::steady_clock::now();
  simulate_study_truth(s);
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const std::uint64_t begin = opt.shard.begin(s.trials_total), end = opt.shard.end(s.trials_total);
  const std::string trials_path = (fs::path(opt.out_dir) / "trials.csv").string();
  const std::string summary_path = (fs::path(opt.out_dir) / "summary.json").string();
  // Resume: the whole trials on disk are the prefix [begin, begin + resumed); the summary
  // is rebuilt from their rows, which read back to the same doubles (as for merge).
  const std::uint64_t resumed = opt.resume ? truncate_to_whole_trials(trials_path, begin) : 0;
  TrialsCsvWriter csv(trials_path, opt.resume);
  SummaryAccumulator acc(s.method_names);
  if (resumed > 0) read_trials_csv(trials_path, [&](const TrialResult& r) { acc.add(r); });
  ProgressBar bar(end - begin, "run ", opt.progress);

  RunInfo info;
  info.seed = s.seed;
  info.trials_requested = s.trials_total;
  info.trial_begin = begin;
  info.shard = opt.shard;
  info.threads = opt.threads;
  info.scenario_name = s.scenario.name;
  info.resolved = s.scenario.resolved;
  info.methods = s.method_names;
  info.method_caveats = s.method_caveats;
  info.fidelity = s.fidelity;
  if (noise_is_coloured(s.scenario.sensor))
    info.crlb_model =
        "Fisher information of the static-interval means at each trial's true parameters under the sensor's "
        "whole noise model for the linear methods (per axis the means' covariance from white noise, bias "
        "instability, random walk, the anti-alias filter and quantization; docs/calibration.md), the "
        "white-noise one for the others (crlb.methods says where a term is not modelled); sample counts and "
        "places of the intervals each estimator was given; known-pose methods: 12 linear parameters "
        "(intrinsic set through the Jacobian); orientation-free methods: intrinsic set with the pose "
        "directions as nuisance parameters (Schur complement). crlb_sd = sqrt(mean over trials of the "
        "bound's variance), efficiency = rmse / crlb_sd";

  std::vector<TiltRow> tilt;
  auto last_partial = std::chrono::steady_clock::now();
  std::uint64_t done = resumed;
  const auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };

  const auto trial_fn = [&](std::uint64_t t) {
    TrialResult r = run_trial(s, t, t == begin ? &tilt : nullptr);
    r.rows = format_trial_rows(r);
    return r;
  };
  const auto commit = [&](TrialResult&& r) {
    csv.write(r);
    acc.add(r);
    ++done;
    bar.update(done);
    if (opt.on_progress) opt.on_progress(done, end - begin);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_partial > std::chrono::seconds(5)) {
      // A valid partial summary on disk at all times: the CSV first, so the summary never
      // counts rows that are not yet written.
      last_partial = now;
      csv.flush();
      info.complete = false;
      info.trials_done = done;
      info.wall_s = wall();
      write_file_atomic(summary_path, build_summary(acc, info).dump(2) + "\n");
    }
  };
  // A valid summary on disk from the start, so even a run killed in its first seconds resumes.
  csv.flush();
  info.complete = false;
  info.trials_done = done;
  info.wall_s = wall();
  write_file_atomic(summary_path, build_summary(acc, info).dump(2) + "\n");
  if (resumed > 0 && opt.plots && resumed < end - begin) {
    try {
      (void)run_trial(s, begin, &tilt);  // the tilt figure's trial
    } catch (const Interrupted&) {
      tilt.clear();
    }
  }
  const auto t_loop = std::chrono::steady_clock::now();
  // std::clock: the process's CPU time, every thread's together, so the cost of a trial is
  // comparable across thread counts (and shows what threads lose to each other).
  const std::clock_t cpu_loop = std::clock();
  run_ordered(begin + resumed, end, opt.threads, trial_fn, commit, opt.stop);
  csv.flush();
  const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count();
  const double loop_cpu_s = static_cast<double>(std::clock() - cpu_loop) / CLOCKS_PER_SEC;
  const std::uint64_t loop_trials = done - resumed;
  bar.finish();

  RunResult res;
  res.note = out.note();
  res.trials_done = done;
  res.trials_resumed = resumed;
  res.complete = done == end - begin;
  res.wall_s = wall();
  info.complete = res.complete;
  info.trials_done = done;
  info.wall_s = res.wall_s;
  info.timing = {
      {"simulate_truth_s", sim_s},
      {"trial_loop_s", loop_s},
      {"trial_loop_trials_per_second", loop_s > 0 ? static_cast<double>(loop_trials) / loop_s : 0.0},
      {"trial_loop_cpu_us_per_trial",
       loop_trials > 0 ? 1e6 * loop_cpu_s / static_cast<double>(loop_trials) : 0.0}};
  res.summary = build_summary(acc, info);
  write_file_atomic(summary_path, res.summary.dump(2) + "\n");
  res.summary_path = summary_path;
  res.trials_path = trials_path;

  if (opt.plots && done > 0) {
    std::vector<TiltTable::Row> rows;
    for (const auto& r : tilt) rows.push_back({r.pose, r.before_deg, r.after_deg});
    TiltTable tt{s.method_names, rows, begin};
    res.plots = write_study_plots(opt.out_dir, res.summary, trials_path, tt);
  }
  // The scratch directories of failed external trials stay (external_estimator.hpp); the
  // rest of the scratch tree, empty, goes.
  std::error_code ec;
  for (const auto& method_dir : fs::directory_iterator(s.work_dir, ec)) {
    std::error_code ec2;
    std::size_t kept = 0;
    for (auto it = fs::directory_iterator(method_dir.path(), ec2); !ec2 && it != fs::directory_iterator();
         it.increment(ec2))
      ++kept;
    res.kept_trial_dirs += kept;
    if (kept == 0) fs::remove(method_dir.path(), ec2);
  }
  if (res.kept_trial_dirs > 0)
    res.work_dir = s.work_dir;
  else
    fs::remove(s.work_dir, ec);
  return res;
}

}  // namespace accelbench::study
