// Cramér–Rao bounds of the interval-mean model: analytic cases, gauge invariance, and the
// empirical covariance of efficient estimators.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/engine/truth.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using study::CrlbInterval;

namespace {

constexpr double g = units::kStandardGravity_mps2;

// The shared test geometries (tests/calib/synth.hpp): the paper's twenty directions, six positions.
std::vector<Vec3> six_directions() { return calib::test::six_position(); }
std::vector<Vec3> dodecahedron() { return calib::test::dodecahedron(); }

std::vector<CrlbInterval> intervals(const std::vector<Vec3>& dirs, double n, const Vec3& sigma) {
  std::vector<CrlbInterval> v;
  for (const auto& d : dirs) v.push_back({g * d, n, sigma});
  return v;
}

model::LinearCalibration misaligned_truth() {
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07,  //
      0.12, 0.988, 0.026,      //
      -0.056, 0.087, 1.021;
  c.b_mps2 = Vec3(-0.739, 0.404, 0.785);
  return c;
}

}  // namespace

TEST(Crlb, KnownPoseSixPositionMatchesClosedForm) {
  // Six poses ±g e_j, n samples each, sd σ_i on axis i. Per axis the information over
  // (M_i0, M_i1, M_i2, b_i) is (n/σ_i²) Σ_k [f_k;1][f_k;1]ᵀ = (n/σ_i²) diag(2g², 2g², 2g², 6),
  // so var(M_ij) = σ_i²/(2 n g²) and var(b_i) = σ_i²/(6 n), uncorrelated.
  const double n = 480;
  const Vec3 sigma(0.05, 0.1, 0.2);
  const auto C = study::crlb_known_pose(intervals(six_directions(), n, sigma));
  ASSERT_TRUE(C.has_value());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR((*C)(3 * i + j, 3 * i + j), sigma[i] * sigma[i] / (2 * n * g * g),
                  1e-12 * sigma[i] * sigma[i]);
    EXPECT_NEAR((*C)(9 + i, 9 + i), sigma[i] * sigma[i] / (6 * n), 1e-15);
  }
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c) {
      if (r != c) {
        EXPECT_NEAR((*C)(r, c), 0.0, 1e-15);
      }
    }
  }
}

TEST(Crlb, KnownPoseTwoPointFlipOneAxis) {
  // Paper case 1 on one axis: ±g on x alone cannot determine the 12 parameters (y, z columns
  // of M unseen) ...
  const Vec3 sigma = Vec3::Constant(0.01);
  EXPECT_FALSE(study::crlb_known_pose(intervals({Vec3::UnitX(), -Vec3::UnitX()}, 500, sigma)).has_value());
  // ... and identical poses repeated are no better than one pose: still singular.
  EXPECT_FALSE(
      study::crlb_known_pose(intervals(std::vector<Vec3>(20, Vec3::UnitZ()), 500, sigma)).has_value());
}

TEST(Crlb, KnownPoseMatchesWeightedLeastSquaresScatter) {
  // Weighted least squares on the interval means is the efficient estimator of the linear
  // model: its covariance equals the CRLB exactly. Draw N = 4000 data sets of means with
  // the model's noise and compare the sample variance of each estimate with the bound.
  // Sample variance / true variance has SE √(2/(N−1)) = 0.0224; tolerance 4 SE.
  const auto dirs = dodecahedron();
  const double n = 460;
  const Vec3 sigma(0.098, 0.07, 0.12);
  const auto ivs = intervals(dirs, n, sigma);
  const auto C = study::crlb_known_pose(ivs);
  ASSERT_TRUE(C.has_value());
  const auto truth = misaligned_truth();
  const int N = 4000;
  Eigen::MatrixXd est(N, 12);
  model::RandomStream rng(7, 0, "crlb_test");
  for (int t = 0; t < N; ++t) {
    for (int i = 0; i < 3; ++i) {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(dirs.size()), 4);
      Eigen::VectorXd y(static_cast<Eigen::Index>(dirs.size()));
      for (std::size_t k = 0; k < dirs.size(); ++k) {
        const Vec3 f = ivs[k].f_B_mps2;
        A.row(static_cast<Eigen::Index>(k)) << f.transpose(), 1.0;
        y[static_cast<Eigen::Index>(k)] =
            truth.M.row(i).dot(f) + truth.b_mps2[i] + sigma[i] / std::sqrt(n) * rng.normal();
      }
      // Equal weights within an axis: ordinary LS is the weighted LS here.
      const Eigen::Vector4d x = A.colPivHouseholderQr().solve(y);
      for (int j = 0; j < 3; ++j) est(t, 3 * i + j) = x[j];
      est(t, 9 + i) = x[3];
    }
  }
  const Eigen::RowVectorXd mean = est.colwise().mean();
  for (int p = 0; p < 12; ++p) {
    const double var = (est.col(p).array() - mean[p]).square().sum() / (N - 1);
    EXPECT_NEAR(var / (*C)(p, p), 1.0, 4 * std::sqrt(2.0 / (N - 1))) << "parameter " << p;
  }
}

TEST(Crlb, OrientationFreeIsInvariantToTriadRotation) {
  // The intrinsic set and its bound cannot depend on how the triad is rotated in the body:
  // M → M R with the data f → Rᵀ f gives the same interval means.
  const auto dirs = dodecahedron();
  const auto truth = misaligned_truth();
  const Mat3 R = model::rotation_from_rotvec(Vec3(0.3, -0.5, 0.9));
  std::vector<CrlbInterval> a = intervals(dirs, 400, Vec3(0.1, 0.1, 0.1)), b = a;
  for (auto& iv : b) iv.f_B_mps2 = R.transpose() * iv.f_B_mps2;
  model::LinearCalibration rotated = truth;
  rotated.M = truth.M * R;
  const auto Ca = study::crlb_orientation_free(truth, a);
  const auto Cb = study::crlb_orientation_free(rotated, b);
  ASSERT_TRUE(Ca && Cb);
  EXPECT_LT((*Ca - *Cb).norm(), 1e-9 * Ca->norm());
}

TEST(Crlb, OrientationFreeIsNoTighterThanKnownPoses) {
  // Unknown poses can only lose information: C_free − J C_known Jᵀ is positive semidefinite.
  const auto dirs = dodecahedron();
  const auto truth = misaligned_truth();
  const auto ivs = intervals(dirs, 400, Vec3(0.1, 0.08, 0.12));
  const auto Cf = study::crlb_orientation_free(truth, ivs);
  const auto Ck = study::crlb_known_pose(ivs);
  ASSERT_TRUE(Cf && Ck);
  const Eigen::Matrix<double, 9, 12> J = calib::intrinsic_jacobian(truth);
  const Eigen::MatrixXd D = *Cf - J * *Ck * J.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (D + D.transpose()));
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9 * Cf->diagonal().maxCoeff());
  // And strictly larger for the gains (the scale is partly confounded with the unknown tilt).
  EXPECT_GT(D.diagonal().head<3>().minCoeff(), 0.0);
}

TEST(Crlb, OrientationFreeTooFewPosesHasNoBound) {
  // 9 intrinsic + 2 per pose unknowns, 3 equations per pose: fewer than 9 poses cannot work.
  auto dirs = dodecahedron();
  dirs.resize(8);
  EXPECT_FALSE(study::crlb_orientation_free(misaligned_truth(), intervals(dirs, 400, Vec3::Constant(0.1)))
                   .has_value());
}

TEST(Crlb, OrientationFreeMatchesMaximumLikelihoodScatter) {
  // calib::orientation_free is the maximum-likelihood estimator of the same model (unknown
  // directions, weights n/s²); at this signal-to-noise it is efficient, so its scatter over
  // N = 1500 noisy data sets must match the bound: variance ratio SE √(2/(N−1)) = 0.0365,
  // tolerance 4 SE (0.146).
  const auto dirs = dodecahedron();
  const double n = 460;
  const Vec3 sigma = Vec3::Constant(0.098);  // 0.01 g per sample, as seed_3d_dodecahedron
  const auto truth = misaligned_truth();
  const auto ivs = intervals(dirs, n, sigma);
  const auto C = study::crlb_orientation_free(truth, ivs);
  ASSERT_TRUE(C.has_value());
  const Eigen::Matrix<double, 9, 1> t = model::intrinsic_of(truth).vector();
  const int N = 1500;
  Eigen::MatrixXd err(N, 9);
  model::RandomStream rng(11, 0, "crlb_of_test");
  for (int k = 0; k < N; ++k) {
    calib::CalibInput in;
    for (const auto& iv : ivs) {
      calib::PoseObservation o;
      o.mean_mps2 = truth.forward(iv.f_B_mps2);
      for (int i = 0; i < 3; ++i) o.mean_mps2[i] += sigma[i] / std::sqrt(n) * rng.normal();
      o.sd_mps2 = sigma;
      o.samples = n;
      in.poses.push_back(o);
    }
    const calib::Estimate e = calib::estimate("orientation_free", in);
    for (int p = 0; p < 9; ++p) err(k, p) = e.values[p] - t[p];
  }
  for (int p = 0; p < 9; ++p) {
    const double mse = err.col(p).squaredNorm() / N;
    EXPECT_NEAR(mse / (*C)(p, p), 1.0, 4 * std::sqrt(2.0 / (N - 1)))
        << model::Intrinsic::names()[static_cast<std::size_t>(p)];
  }
}

namespace {

// Fisher information Jᵀ W J of the interval means over the parameters x, with J by central
// differences of means(x) (3 per interval, axis-major within an interval).
template <class Means>
Eigen::MatrixXd numerical_information(const Means& means, const Eigen::VectorXd& x,
                                      const std::vector<CrlbInterval>& ivs) {
  const auto K = static_cast<Eigen::Index>(ivs.size());
  Eigen::MatrixXd J(3 * K, x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (means(xp) - means(xm)) / (2 * h);
  }
  Eigen::VectorXd w(3 * K);
  for (Eigen::Index k = 0; k < K; ++k)
    for (int i = 0; i < 3; ++i) {
      const double s = ivs[static_cast<std::size_t>(k)].sigma_mps2[i];
      w(3 * k + i) = ivs[static_cast<std::size_t>(k)].samples / (s * s);
    }
  return J.transpose() * w.asDiagonal() * J;
}

}  // namespace

TEST(Crlb, KnownPoseEqualsTheNumericalInformationInverse) {
  // Independent of the analytic ∂m/∂(M, b): central differences of m_k = M f_k + b over the 12
  // parameters, unequal σ per axis and per interval, inverted in full. Caught when broken: the
  // weight of axis i taken from another axis, b's column placed at 3i+3 instead of 9+i.
  auto ivs = intervals(dodecahedron(), 300, Vec3(0.05, 0.09, 0.14));
  for (std::size_t k = 0; k < ivs.size(); ++k) {
    ivs[k].samples += 17.0 * static_cast<double>(k);
    ivs[k].sigma_mps2 *= 1.0 + 0.05 * static_cast<double>(k % 4);
  }
  const auto truth = misaligned_truth();
  Eigen::VectorXd x(12);
  for (int p = 0; p < 9; ++p) x(p) = truth.M(p / 3, p % 3);
  x.tail<3>() = truth.b_mps2;
  const auto means = [&](const Eigen::VectorXd& p) {
    Mat3 M;
    for (int q = 0; q < 9; ++q) M(q / 3, q % 3) = p(q);
    Eigen::VectorXd m(3 * static_cast<Eigen::Index>(ivs.size()));
    for (std::size_t k = 0; k < ivs.size(); ++k)
      m.segment<3>(3 * static_cast<Eigen::Index>(k)) = M * ivs[k].f_B_mps2 + p.tail<3>();
    return m;
  };
  const Eigen::MatrixXd expect = numerical_information(means, x, ivs).inverse();
  const auto C = study::crlb_known_pose(ivs);
  ASSERT_TRUE(C.has_value());
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c)
      EXPECT_NEAR((*C)(r, c), expect(r, c), 1e-6 * std::sqrt(expect(r, r) * expect(c, c))) << r << "," << c;
}

TEST(Crlb, CanonicalTriadHasTheAnglesItIsBuiltFrom) {
  // The triad the orientation-free bound differentiates: unit rows whose pairwise angles are the
  // arguments (read back by model::intrinsic_of, an independent formula), x along e_x, y in xy.
  for (const Vec3& a : {Vec3(1.5, 1.6, 1.45), Vec3(1.2, 1.9, 1.7), Vec3(M_PI / 2, M_PI / 2, M_PI / 2)}) {
    model::LinearCalibration c;
    c.M = study::canonical_triad(a[0], a[1], a[2]);
    const auto in = model::intrinsic_of(c);
    EXPECT_NEAR(in.angle_xy_rad, a[0], 1e-12);
    EXPECT_NEAR(in.angle_xz_rad, a[1], 1e-12);
    EXPECT_NEAR(in.angle_yz_rad, a[2], 1e-12);
    EXPECT_LT((in.gain - Vec3::Ones()).norm(), 1e-12);
    EXPECT_EQ(c.M(0, 1), 0.0);
    EXPECT_EQ(c.M(0, 2), 0.0);
    EXPECT_EQ(c.M(1, 2), 0.0);
    EXPECT_GT(c.M(2, 2), 0.0);
  }
}

TEST(Crlb, OrientationFreeEqualsTheFullInformationInverse) {
  // Independent of the bound's analytic Jacobian and its Schur complement: the parameters are
  // the 9 intrinsic ones plus each interval's direction as two spherical angles (polar,
  // azimuth), m_k = diag(k) T(angles) |f_k| u_k + b; the (9 + 2K)² information by central
  // differences, inverted in full, its 9×9 corner. Unequal σ per axis and per interval.
  // Tolerance 1e-5 relative (difference steps of 1e-6, condition number ~1e3). Caught when
  // broken: the gain column J(i, i) = v_i instead of (T v)_i, the Schur term added instead of
  // subtracted, one tangent direction dropped (a 1-column nuisance block).
  auto ivs = intervals(dodecahedron(), 300, Vec3(0.05, 0.09, 0.14));
  for (std::size_t k = 0; k < ivs.size(); ++k) {
    ivs[k].samples += 17.0 * static_cast<double>(k);
    ivs[k].sigma_mps2 *= 1.0 + 0.05 * static_cast<double>(k % 4);
  }
  const auto truth = misaligned_truth();
  const model::Intrinsic in = model::intrinsic_of(truth);
  const Mat3 KT =
      in.gain.asDiagonal() * study::canonical_triad(in.angle_xy_rad, in.angle_xz_rad, in.angle_yz_rad);
  const Mat3 R = KT.inverse() * truth.M;  // the triad's rotation, absorbed into the directions
  const auto K = static_cast<Eigen::Index>(ivs.size());
  Eigen::VectorXd x(9 + 2 * K);
  x.head<9>() = in.vector();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3 u = (R * ivs[static_cast<std::size_t>(k)].f_B_mps2).normalized();
    x(9 + 2 * k) = std::acos(u.z());
    x(9 + 2 * k + 1) = std::atan2(u.y(), u.x());
  }
  const auto means = [&](const Eigen::VectorXd& p) {
    const Mat3 KTp = p.head<3>().asDiagonal() * study::canonical_triad(p(3), p(4), p(5));
    Eigen::VectorXd m(3 * K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const double th = p(9 + 2 * k), ph = p(9 + 2 * k + 1);
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m.segment<3>(3 * k) = KTp * (ivs[static_cast<std::size_t>(k)].f_B_mps2.norm() * u) + p.segment<3>(6);
    }
    return m;
  };
  // The model reproduces the true means at x (else the comparison is at another point).
  const Eigen::VectorXd m0 = means(x);
  for (Eigen::Index k = 0; k < K; ++k)
    ASSERT_LT((m0.segment<3>(3 * k) - truth.forward(ivs[static_cast<std::size_t>(k)].f_B_mps2)).norm(),
              1e-12);
  const Eigen::MatrixXd expect = numerical_information(means, x, ivs).inverse().topLeftCorner(9, 9);
  const auto C = study::crlb_orientation_free(truth, ivs);
  ASSERT_TRUE(C.has_value());
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c)
      EXPECT_NEAR((*C)(r, c), expect(r, c), 1e-5 * std::sqrt(expect(r, r) * expect(c, c)))
          << model::Intrinsic::names()[static_cast<std::size_t>(r)] << ","
          << model::Intrinsic::names()[static_cast<std::size_t>(c)];
}

TEST(Crlb, EachCaveatAppearsExactlyWhenItsTermIsOn) {
  // The white-noise bound is a bound only without coloured noise, filtering, quantization,
  // spikes, timing faults and defects outside the linear model: each term switched on alone
  // gives exactly its own caveat, and white noise with the linear defects gives none (the
  // summary's crlb.is_bound is caveats.empty()). Caught when broken: a term's check dropped,
  // the spike caveat raised on rate alone (size 0 is no spike), white noise reported as a caveat.
  model::SensorParams base;
  base.noise.noise_density_mps2_rthz = Vec3::Constant(1e-3);
  base.det.K0_mps2 = Vec3(0.1, -0.2, 0.3);
  base.det.M_dev(0, 1) = 0.01;
  base.noise.turn_on_bias_sd_mps2 = Vec3::Constant(1e-3);  // a per-trial draw: still white within a trial
  EXPECT_TRUE(study::crlb_caveats(base).empty());
  using Set = std::function<void(model::SensorParams&)>;
  const std::vector<std::pair<std::string, Set>> terms = {
      {"bias instability (coloured noise)",
       [](model::SensorParams& s) {
         s.noise.bias_instability_mps2[1] = 1e-4;
         s.noise.bias_instability_tau_s[1] = 10;
       }},
      {"bias random walk (coloured noise)",
       [](model::SensorParams& s) { s.noise.random_walk_mps3_rthz[2] = 1e-5; }},
      {"anti-alias filter (correlated samples)",
       [](model::SensorParams& s) {
         s.acq.antialias_order = 2;
         s.acq.antialias_bandwidth_hz = 20;
       }},
      {"quantization", [](model::SensorParams& s) { s.acq.resolution_mps2 = 1e-3; }},
      {"spikes (non-Gaussian noise)",
       [](model::SensorParams& s) {
         s.noise.spike_rate_hz = 0.1;
         s.noise.spike_size_mps2 = 1.0;
       }},
      {"timing jitter or dropped samples", [](model::SensorParams& s) { s.acq.timestamp_jitter_s = 1e-5; }},
      {"timing jitter or dropped samples", [](model::SensorParams& s) { s.acq.drop_probability = 0.01; }},
  };
  for (const auto& [caveat, set] : terms) {
    model::SensorParams s = base;
    set(s);
    EXPECT_EQ(study::crlb_caveats(s), std::vector<std::string>{caveat});
  }
  const std::string nonlinear = "nonlinear terms (K2, K3, cross-coupling)";
  const std::string asymmetry = "scale asymmetry", temperature = "temperature terms (TB, TSF)";
  const std::vector<std::pair<Vec3 model::Deterministic::*, std::string>> defects = {
      {&model::Deterministic::dK1_asym, asymmetry},      {&model::Deterministic::K2_per_mps2, nonlinear},
      {&model::Deterministic::K3_per_mps2sq, nonlinear}, {&model::Deterministic::Kip_per_mps2, nonlinear},
      {&model::Deterministic::Kio_per_mps2, nonlinear},  {&model::Deterministic::TB_mps2_per_K, temperature},
      {&model::Deterministic::TSF_per_K, temperature}};
  for (const auto& [field, caveat] : defects) {
    model::SensorParams s = base;
    (s.det.*field)[0] = 1e-4;
    EXPECT_EQ(study::crlb_caveats(s), std::vector<std::string>{caveat});
  }
  // A term the estimator's bound models is no caveat for it, the others still are. Caught when
  // broken: the mask ignored, or one bit masking every term.
  {
    model::SensorParams s = base;
    s.det.TB_mps2_per_K[0] = 1e-4;
    s.det.K2_per_mps2[1] = 1e-4;
    EXPECT_EQ(study::crlb_caveats(s, study::kCrlbTemperature), std::vector<std::string>{nonlinear});
    EXPECT_EQ(study::crlb_caveats(s, study::kCrlbNonlinear), std::vector<std::string>{temperature});
    EXPECT_TRUE(study::crlb_caveats(s, study::kCrlbNonlinear | study::kCrlbTemperature).empty());
    // By method: the thermal fit models the temperature terms, the tumble the nonlinear ones (and
    // the asymmetry only with its column), known_pose neither.
    study::Scenario sc;
    sc.sensor = s;
    EXPECT_EQ(study::method_caveats("known_pose_thermal", sc), std::vector<std::string>{nonlinear});
    EXPECT_EQ(study::method_caveats("ieee1293_tumble", sc), std::vector<std::string>{temperature});
    EXPECT_EQ(study::method_caveats("known_pose", sc), (std::vector<std::string>{nonlinear, temperature}));
    sc.sensor.det.dK1_asym[0] = 5e-4;
    EXPECT_EQ(study::method_caveats("ieee1293_tumble", sc),
              (std::vector<std::string>{"scale asymmetry", temperature}));
    sc.calibration.tumble_asymmetry = true;
    EXPECT_EQ(study::method_caveats("ieee1293_tumble", sc), std::vector<std::string>{temperature});
  }
  // Spike rate without a size, or a size without a rate, adds no outliers.
  model::SensorParams s = base;
  s.noise.spike_rate_hz = 0.1;
  EXPECT_TRUE(study::crlb_caveats(s).empty());
}

TEST(Crlb, SummarySaysWhetherTheBoundIsABound) {
  // summary.json's crlb block: is_bound true and no caveats for the default scenario (white
  // noise, linear defects); with a bias random walk on, is_bound false (the noise method's
  // bound does not model it), that caveat alone and
  // the note that crlb_sd is the white-noise figure. Caught when broken: is_bound written as
  // true whatever the caveats, the caveats of the scenario's sensor not passed to the summary.
  const std::string dodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
  const auto crlb_of = [&](const std::vector<std::string>& sets, const std::string& name) {
    const std::filesystem::path d =
        std::filesystem::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "crlb" / name;
    std::filesystem::remove_all(d);
    study::RunOptions o;
    o.trials = 2;
    o.out_dir = d.string();
    o.plots = false;
    o.methods = {"known_pose"};
    study::run_study(study::load_scenario(dodeca, sets), o);
    return study::read_summary((d / "summary.json").string())["crlb"];
  };
  const auto white = crlb_of({}, "white");
  EXPECT_TRUE(white["is_bound"].get<bool>()) << white.dump();
  EXPECT_TRUE(white["caveats"].empty()) << white.dump();
  EXPECT_FALSE(white.contains("note")) << white.dump();
  const auto walk = crlb_of({"sensor.noise.random_walk_ug_per_s_rthz=10"}, "walk");
  EXPECT_FALSE(walk["is_bound"].get<bool>()) << walk.dump();
  EXPECT_EQ(walk["caveats"].dump(), R"j(["bias random walk (coloured noise)"])j") << walk.dump();
  ASSERT_TRUE(walk.contains("note")) << walk.dump();
  EXPECT_NE(walk["note"].get<std::string>().find("not a bound"), std::string::npos) << walk.dump();
  // Per method: known_pose's bound models the random walk (the whole-noise bound,
  // crlb_known_pose_noise); the noise method's does not, and the study's caveat is its.
  ASSERT_TRUE(walk.contains("methods")) << walk.dump();
  EXPECT_TRUE(walk["methods"]["known_pose"]["is_bound"].get<bool>()) << walk.dump();
  EXPECT_FALSE(walk["methods"]["noise"]["is_bound"].get<bool>()) << walk.dump();
  const auto tb = crlb_of({"sensor.tb_mg_per_c=[0.05,0,0]"}, "thermal");
  EXPECT_EQ(tb["methods"]["known_pose"]["caveats"].dump(), R"j(["temperature terms (TB, TSF)"])j")
      << tb.dump();
  EXPECT_TRUE(tb["methods"]["noise"]["is_bound"].get<bool>()) << tb.dump();
}

TEST(Crlb, WhiteNoiseSigmaScalesWithTheSensitiveAxisInputNotTheScaledOutput) {
  // σ_i = N_i √f_s (1 + c_u |u_i| / g): u is the input on the axis (T C_SB f), before the scale
  // factor; a 10 % scale error must not enter the noise.
  model::SensorParams p;
  p.acq.sample_rate_hz = 100.0;
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-3);
  p.noise.noise_orientation_coeff = Vec3::Constant(0.5);
  p.det.M_dev = Mat3::Identity() * 0.1;
  const double g = 9.80665;
  const Vec3 s = study::white_noise_sigma(p, Vec3(0.0, 0.0, g), p.det.theta0_c);
  const double base = 1e-3 * std::sqrt(100.0);
  EXPECT_NEAR(s[2], base * 1.5, 1e-12 * base);
  EXPECT_NEAR(s[0], base, 1e-12 * base);
}
