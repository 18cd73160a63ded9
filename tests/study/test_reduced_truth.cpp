// Truth and bound of the reduced estimators (two_point, planar_four, ieee1293_tumble): on
// noise-free means made by the sensor model, each estimate equals its mapped truth for every
// defect alone and all together; each bound equals the inverse of a numerically differentiated
// information matrix of the estimator's measurement model.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/reduced_truth.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using study::ReducedPose;

namespace {

constexpr double g = units::kStandardGravity_mps2;
constexpr double kSigma = 0.01, kSamples = 800;  // every pose: sd and sample count of its mean
constexpr double kTempC = 31.0;                  // away from θ0 = 25 °C, so TB and TSF act

// The defects one at a time, then all together (sizes of a poor MEMS part, so that second-order
// couplings are far above rounding).
std::vector<std::pair<std::string, model::Deterministic>> defect_cases() {
  std::vector<std::pair<std::string, model::Deterministic>> v;
  const auto with = [&](const std::string& n, const std::function<void(model::Deterministic&)>& f) {
    model::Deterministic d;
    f(d);
    v.emplace_back(n, d);
  };
  with("K0", [](auto& d) { d.K0_mps2 = Vec3(0.02, -0.03, 0.05); });
  with("scale", [](auto& d) { d.M_dev.diagonal() = Vec3(3e-3, -2e-3, 5e-3); });
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c)
        with("M_dev" + std::to_string(r) + std::to_string(c), [&](auto& d) { d.M_dev(r, c) = 4e-3; });
  with("C_SB", [](auto& d) { d.C_SB_rotvec_rad = Vec3(2e-3, -3e-3, 1.5e-3); });
  with("K2", [](auto& d) { d.K2_per_mps2 = Vec3(4e-4, -2e-4, -3e-4); });
  with("K3", [](auto& d) { d.K3_per_mps2sq = Vec3(8e-5, 3e-5, 5e-5); });
  with("Kip", [](auto& d) { d.Kip_per_mps2 = Vec3(1.5e-4, 2e-4, -1e-4); });
  with("Kio", [](auto& d) { d.Kio_per_mps2 = Vec3(-1e-4, 1.2e-4, 2e-4); });
  with("TB_TSF", [](auto& d) {
    d.TB_mps2_per_K = Vec3(1e-3, -2e-3, 5e-4);
    d.TSF_per_K = Vec3(2e-4, -1e-4, 3e-4);
  });
  model::Deterministic all;
  for (const auto& [n, d] : v) {
    all.K0_mps2 += d.K0_mps2;
    all.M_dev += d.M_dev;
    all.C_SB_rotvec_rad += d.C_SB_rotvec_rad;
    all.K2_per_mps2 += d.K2_per_mps2;
    all.K3_per_mps2sq += d.K3_per_mps2sq;
    all.Kip_per_mps2 += d.Kip_per_mps2;
    all.Kio_per_mps2 += d.Kio_per_mps2;
    all.TB_mps2_per_K += d.TB_mps2_per_K;
    all.TSF_per_K += d.TSF_per_K;
  }
  v.emplace_back("all", all);
  return v;
}

const Vec3 kTurnOn(4e-3, -6e-3, 2e-3);

// Noise-free interval means of the sensor at the nominal poses, as the estimators get them.
calib::CalibInput noise_free_input(const model::Deterministic& det, const std::vector<Vec3>& up) {
  const model::DeterministicModel m(det);
  calib::CalibInput in;
  for (const auto& u : up) {
    calib::PoseObservation p;
    p.mean_mps2 = m.output<double>(g * u, Vec3::Zero(), Vec3::Zero(), kTempC) + kTurnOn;
    p.sd_mps2 = Vec3::Constant(kSigma);
    p.samples = kSamples;
    p.up_B = u;
    in.poses.push_back(p);
  }
  return in;
}

std::vector<ReducedPose> reduced_poses(const std::vector<Vec3>& up) {
  std::vector<ReducedPose> v;
  for (const auto& u : up) v.push_back({u, Vec3::Constant(kSamples / (kSigma * kSigma)), kTempC});
  return v;
}

// Rounding floor of a parameter: means are exact to ~1e-15 m/s², so 1e-12 m/s² carried to the
// parameter's unit (a power of g) is a thousand times above it.
double floor_of(const std::string& name) {
  const std::string u = calib::parameter_unit(name);
  if (u == "m/s^2") return 1e-12;
  if (name.rfind("K3", 0) == 0) return 1e-12 / (g * g * g);
  if (name.rfind("K2", 0) == 0 || name.rfind("Kip", 0) == 0 || name.rfind("Kio", 0) == 0)
    return 1e-12 / (g * g);
  return 1e-12 / g;
}

void expect_equal(const calib::Estimate& e, const Eigen::VectorXd& truth, const std::string& label) {
  ASSERT_EQ(truth.size(), e.values.size()) << label;
  for (Eigen::Index q = 0; q < truth.size(); ++q) {
    const std::string& n = e.names[static_cast<std::size_t>(q)];
    EXPECT_NEAR(e.values(q), truth(q), 1e-9 * std::abs(truth(q)) + floor_of(n)) << label << " " << n;
  }
}

// Inverse of Jᵀ W J with J = ∂means/∂params by central differences (step 1e-6 × max(|θ|, 0.1): the
// models are smooth, truncation ~1e-12 relative) of forward(params) → means stacked per axis.
Eigen::MatrixXd numerical_bound(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& forward,
                                const Eigen::VectorXd& theta, const Eigen::VectorXd& w) {
  const Eigen::VectorXd m0 = forward(theta);
  Eigen::MatrixXd J(m0.size(), theta.size());
  for (Eigen::Index c = 0; c < theta.size(); ++c) {
    const double h = 1e-6 * std::max(std::abs(theta(c)), 0.1);
    Eigen::VectorXd tp = theta, tm = theta;
    tp(c) += h;
    tm(c) -= h;
    J.col(c) = (forward(tp) - forward(tm)) / (2 * h);
  }
  return (J.transpose() * w.asDiagonal() * J).inverse();
}

void expect_close_matrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rel) {
  ASSERT_EQ(a.rows(), b.rows());
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    for (Eigen::Index c = 0; c < a.cols(); ++c)
      EXPECT_NEAR(a(r, c), b(r, c), rel * std::sqrt(std::abs(b(r, r) * b(c, c)))) << r << "," << c;
}

}  // namespace

TEST(ReducedTruth, TwoPointEqualsTheNoiseFreeEstimateForEveryDefect) {
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<Vec3> up = {Vec3::Unit(axis), -Vec3::Unit(axis)};
    for (const auto& [name, det] : defect_cases()) {
      auto in = noise_free_input(det, up);
      const calib::Estimate e = calib::estimate("two_point", in);
      const auto tb = study::two_point_truth_bound(det, kTurnOn, reduced_poses(up), axis, g);
      expect_equal(e, tb.truth, name + " axis " + std::to_string(axis));
    }
  }
  // The linear case in closed form: k = M_aa, b = K0_a + turn-on.
  model::Deterministic d;
  d.M_dev(2, 2) = 6075.411e-6;
  d.M_dev(2, 0) = 1e-3;
  d.K0_mps2(2) = -0.7;
  const auto tb =
      study::two_point_truth_bound(d, kTurnOn, reduced_poses({Vec3::UnitZ(), -Vec3::UnitZ()}), 2, g);
  EXPECT_NEAR(tb.truth(0), 1.006075411, 1e-14);  // means of ~g: rounding 1e-15 g
  EXPECT_NEAR(tb.truth(1), -0.7 + kTurnOn(2), 1e-13);
}

TEST(ReducedTruth, TwoPointBoundIsTheInverseInformation) {
  // m± = b ± k g with weights w±: the bound is (k, b) covariance of the two means.
  std::vector<ReducedPose> p = reduced_poses({Vec3::UnitZ(), -Vec3::UnitZ()});
  p[1].weight *= 0.5;  // unequal intervals: the k-b correlation appears
  const auto tb = study::two_point_truth_bound(model::Deterministic{}, Vec3::Zero(), p, 2, g);
  ASSERT_TRUE(tb.bound.has_value());
  const auto forward = [](const Eigen::VectorXd& t) {
    Eigen::VectorXd m(2);
    m << t(1) + t(0) * g, t(1) - t(0) * g;
    return m;
  };
  Eigen::VectorXd w(2);
  w << p[0].weight(2), p[1].weight(2);
  expect_close_matrix(*tb.bound, numerical_bound(forward, tb.truth, w), 1e-7);
}

TEST(ReducedTruth, PlanarFourEqualsTheNoiseFreeEstimateForEveryDefect) {
  for (const auto& plane : {std::array<int, 2>{0, 2}, std::array<int, 2>{0, 1}, std::array<int, 2>{1, 2}}) {
    const std::vector<Vec3> up = {Vec3::Unit(plane[1]), -Vec3::Unit(plane[1]), -Vec3::Unit(plane[0]),
                                  Vec3::Unit(plane[0])};
    for (const auto& [name, det] : defect_cases()) {
      auto in = noise_free_input(det, up);
      in.plane_axes = plane;
      const calib::Estimate e = calib::estimate("planar_four", in);
      const auto tb = study::planar_four_truth_bound(det, kTurnOn, reduced_poses(up), e.names, g);
      expect_equal(e, tb.truth, name + " plane " + std::to_string(plane[0]) + std::to_string(plane[1]));
    }
  }
}

TEST(ReducedTruth, PlanarFourBoundIsTheInverseInformation) {
  model::Deterministic d;
  d.M_dev(0, 2) = 0.053;
  d.M_dev(2, 0) = 0.13;
  d.M_dev(0, 0) = -7e-4;
  const std::vector<Vec3> up = {Vec3::UnitZ(), -Vec3::UnitZ(), -Vec3::UnitX(), Vec3::UnitX()};
  std::vector<ReducedPose> p = reduced_poses(up);
  for (std::size_t k = 0; k < p.size(); ++k) p[k].weight *= 1.0 + 0.3 * static_cast<double>(k);
  const std::vector<std::string> names = {"k_x", "b_x", "alpha_x", "k_z", "b_z", "alpha_z"};
  const auto tb = study::planar_four_truth_bound(d, Vec3::Zero(), p, names, g);
  ASSERT_TRUE(tb.bound.has_value());
  // Means of axis x at the four poses, then of axis z: m(±i) = b ± g k cos α, m(±j) = b ± g k sin α.
  const auto forward = [&](const Eigen::VectorXd& t) {
    Eigen::VectorXd m(8);
    for (int q = 0; q < 2; ++q) {
      const int i = q == 0 ? 0 : 2;
      const double k = t(3 * q), b = t(3 * q + 1), a = t(3 * q + 2);
      for (std::size_t s = 0; s < 4; ++s) {
        const Vec3 f = g * up[s];
        const int j = 2 - i;
        m(4 * q + static_cast<Eigen::Index>(s)) = b + k * (std::cos(a) * f(i) + std::sin(a) * f(j));
      }
    }
    return m;
  };
  Eigen::VectorXd w(8);
  for (int q = 0; q < 2; ++q)
    for (std::size_t s = 0; s < 4; ++s) w(4 * q + static_cast<Eigen::Index>(s)) = p[s].weight(q == 0 ? 0 : 2);
  expect_close_matrix(*tb.bound, numerical_bound(forward, tb.truth, w), 1e-6);
}

TEST(ReducedTruth, TumbleEqualsTheNoiseFreeEstimateForEveryDefect) {
  for (int n : {12, 8, 4, 16}) {
    const std::vector<Vec3> up = calib::test::tumble(n);
    for (const auto& [name, det] : defect_cases()) {
      auto in = noise_free_input(det, up);
      const calib::Estimate e = calib::estimate("ieee1293_tumble", in);
      const auto tb = study::tumble_truth_bound(det, kTurnOn, reduced_poses(up), e.names, g);
      expect_equal(e, tb.truth, name + " N = " + std::to_string(n));
    }
  }
}

TEST(ReducedTruth, TumbleHarmonicsOfAnAlignedAxisAreTheSpecTable) {
  // sensor-model.md §7 with Kpp = 0: no misalignment, axis 0 in the tumble about y (p = 2).
  model::Deterministic d;
  d.K0_mps2(0) = 0.02;
  d.M_dev(0, 0) = 3e-3;
  d.K2_per_mps2(0) = 4e-4;
  d.K3_per_mps2sq(0) = 8e-5;
  d.Kio_per_mps2(0) = 1.5e-4;  // axis 0's output axis is 2 = the tumble plane's p
  const double K1 = 1 + 3e-3;
  const auto h = study::tumble_harmonics(d, Vec3::Zero(), 0, 0, 2, g, 25.0);
  EXPECT_NEAR(h(0), 0.02 + K1 * 4e-4 * g * g / 2, 1e-15);
  EXPECT_NEAR(h(1), K1 * g * (1 + 0.75 * 8e-5 * g * g), 1e-13);
  EXPECT_NEAR(h(2), 0.0, 1e-15);
  EXPECT_NEAR(h(3), K1 * 4e-4 * g * g / 2, 1e-15);
  EXPECT_NEAR(h(4), K1 * 1.5e-4 * g * g / 2, 1e-15);
  EXPECT_NEAR(h(5), K1 * 8e-5 * g * g * g / 4, 1e-15);
  EXPECT_NEAR(h(6), 0.0, 1e-15);
}

TEST(ReducedTruth, TumbleBoundIsTheInverseInformation) {
  // The estimator's measurement model in its own parameters (per in-plane axis j):
  //   c3 = K1 K3 g³/4, c1 = K1 g + 3 c3, s1 = K1 δ g, s2 = K1 K_x g²/2, c2 = K1 K2 g²/2,
  //   c0 = K0 + c2, means = X c; the tumble axis's means are K0 + a cos θ + b sin θ.
  const auto cases = defect_cases();
  const model::Deterministic& det = cases.back().second;
  const std::vector<Vec3> up = calib::test::tumble(12);
  std::vector<ReducedPose> p = reduced_poses(up);
  for (std::size_t k = 0; k < p.size(); ++k) p[k].weight *= 1.0 + 0.05 * static_cast<double>(k % 5);
  auto in = noise_free_input(det, up);
  const calib::Estimate e = calib::estimate("ieee1293_tumble", in);
  const auto tb = study::tumble_truth_bound(det, kTurnOn, p, e.names, g);
  ASSERT_TRUE(tb.bound.has_value());
  ASSERT_EQ(e.names.size(), 13u);  // K0_1 and 6 per in-plane axis
  const auto idx = [&](const std::string& n) { return static_cast<Eigen::Index>(e.index(n)); };
  const auto K = static_cast<Eigen::Index>(up.size());
  const auto forward = [&](const Eigen::VectorXd& t) {
    Eigen::VectorXd m(3 * K);
    for (int j : {0, 1, 2}) {
      for (Eigen::Index k = 0; k < K; ++k) {
        if (j == 1) {  // the tumble axis: K0 and its slopes toward the plane (nuisance, last)
          const double th =
              std::atan2(up[static_cast<std::size_t>(k)](0), up[static_cast<std::size_t>(k)](2));
          m(K * j + k) = t(idx("K0_1")) + t(13) * std::cos(th) + t(14) * std::sin(th);
          continue;
        }
        const int pp = 2 - j;
        const std::string s = std::to_string(j);
        const double K1 = t(idx("K1_" + s)), K3 = t(idx("K3_" + s)), K2 = t(idx("K2_" + s));
        const double Kx = t(idx((j == 0 ? "Kio_" : "Kip_") + s)),
                     dl = t(idx("delta_" + s + "_" + std::to_string(pp)));
        const double c3 = K1 * K3 * g * g * g / 4, c1 = K1 * g + 3 * c3, s1 = K1 * dl * g;
        const double s2 = K1 * Kx * g * g / 2, c2 = K1 * K2 * g * g / 2, c0 = t(idx("K0_" + s)) + c2;
        const double th = std::atan2(up[static_cast<std::size_t>(k)](pp), up[static_cast<std::size_t>(k)](j));
        m(K * j + k) = c0 + c1 * std::cos(th) + s1 * std::sin(th) + c2 * std::cos(2 * th) +
                       s2 * std::sin(2 * th) + c3 * std::cos(3 * th);
      }
    }
    return m;
  };
  Eigen::VectorXd w(3 * K);
  for (int j = 0; j < 3; ++j)
    for (Eigen::Index k = 0; k < K; ++k) w(K * j + k) = p[static_cast<std::size_t>(k)].weight(j);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(15);
  theta.head(13) = tb.truth;
  // The marginal bound of the 13 is the leading block of the inverse with the nuisance in.
  expect_close_matrix(*tb.bound, numerical_bound(forward, theta, w).topLeftCorner(13, 13), 1e-6);
}

// The scale asymmetry with the asymmetry column: alone on an aligned sensor the estimate is δK1
// itself; with every other defect (misalignment moves the sign change of u off cos θ = 0) the
// estimate still equals the mapped truth, at every N that separates it.
TEST(ReducedTruth, TumbleAsymmetryEqualsTheNoiseFreeEstimate) {
  // None on the tumble axis y: its fit (1, cos θ, sin θ) has no asymmetry column, so there δK1
  // times its misalignment toward the plane would show as K0_1 error (outside its model).
  const Vec3 dK1(5e-3, 0.0, -3e-3);
  model::Deterministic alone;
  alone.dK1_asym = dK1;
  model::Deterministic all = defect_cases().back().second;
  all.dK1_asym = dK1;
  for (int n : {8, 12, 16, 24}) {
    const std::vector<Vec3> up = calib::test::tumble(n);
    for (const auto& [name, det] : {std::pair{"dK1", alone}, std::pair{"all", all}}) {
      auto in = noise_free_input(det, up);
      in.tumble_asymmetry = true;
      const calib::Estimate e = calib::estimate("ieee1293_tumble", in);
      ASSERT_GE(e.index("dK1_0"), 0) << n;
      ASSERT_GE(e.index("dK1_2"), 0) << n;
      const auto tb = study::tumble_truth_bound(det, kTurnOn, reduced_poses(up), e.names, g);
      expect_equal(e, tb.truth, std::string(name) + " N = " + std::to_string(n));
      if (std::string(name) == "dK1") {
        EXPECT_NEAR(e.values(e.index("dK1_0")), dK1(0), 1e-12) << n;
        EXPECT_NEAR(e.values(e.index("dK1_2")), dK1(2), 1e-12) << n;
      }
    }
  }
  // Without the column the asymmetry is outside the model: it biases K0 and K2 (their truth
  // leaves it out), which is what the column is for.
  auto in = noise_free_input(alone, calib::test::tumble(12));
  const calib::Estimate e = calib::estimate("ieee1293_tumble", in);
  EXPECT_EQ(e.index("dK1_0"), -1);
  const auto tb =
      study::tumble_truth_bound(alone, kTurnOn, reduced_poses(calib::test::tumble(12)), e.names, g);
  const auto k2 = static_cast<Eigen::Index>(e.index("K2_0"));
  EXPECT_GT(std::abs(e.values(k2) - tb.truth(k2)), 1e-4);
}

TEST(ReducedTruth, TumbleAsymmetryBoundIsTheInverseInformation) {
  // As TumbleBoundIsTheInverseInformation, each in-plane axis's means gaining a |cos θ| with
  // a = K1 dK1 g.
  model::Deterministic det = defect_cases().back().second;
  det.dK1_asym = Vec3(5e-3, 0.0, -3e-3);
  const std::vector<Vec3> up = calib::test::tumble(12);
  std::vector<ReducedPose> p = reduced_poses(up);
  for (std::size_t k = 0; k < p.size(); ++k) p[k].weight *= 1.0 + 0.05 * static_cast<double>(k % 5);
  auto in = noise_free_input(det, up);
  in.tumble_asymmetry = true;
  const calib::Estimate e = calib::estimate("ieee1293_tumble", in);
  const auto tb = study::tumble_truth_bound(det, kTurnOn, p, e.names, g);
  ASSERT_TRUE(tb.bound.has_value());
  ASSERT_EQ(e.names.size(), 15u);  // K0_1 and 7 per in-plane axis
  const auto idx = [&](const std::string& n) { return static_cast<Eigen::Index>(e.index(n)); };
  const auto K = static_cast<Eigen::Index>(up.size());
  const auto forward = [&](const Eigen::VectorXd& t) {
    Eigen::VectorXd m(3 * K);
    for (int j : {0, 1, 2}) {
      for (Eigen::Index k = 0; k < K; ++k) {
        if (j == 1) {
          const double th =
              std::atan2(up[static_cast<std::size_t>(k)](0), up[static_cast<std::size_t>(k)](2));
          m(K * j + k) = t(idx("K0_1")) + t(15) * std::cos(th) + t(16) * std::sin(th);
          continue;
        }
        const int pp = 2 - j;
        const std::string s = std::to_string(j);
        const double K1 = t(idx("K1_" + s)), K3 = t(idx("K3_" + s)), K2 = t(idx("K2_" + s));
        const double Kx = t(idx((j == 0 ? "Kio_" : "Kip_") + s)),
                     dl = t(idx("delta_" + s + "_" + std::to_string(pp))), dK = t(idx("dK1_" + s));
        const double c3 = K1 * K3 * g * g * g / 4, c1 = K1 * g + 3 * c3, s1 = K1 * dl * g;
        const double s2 = K1 * Kx * g * g / 2, c2 = K1 * K2 * g * g / 2, c0 = t(idx("K0_" + s)) + c2;
        const double a = K1 * dK * g;
        const double th = std::atan2(up[static_cast<std::size_t>(k)](pp), up[static_cast<std::size_t>(k)](j));
        m(K * j + k) = c0 + c1 * std::cos(th) + s1 * std::sin(th) + c2 * std::cos(2 * th) +
                       s2 * std::sin(2 * th) + c3 * std::cos(3 * th) + a * std::abs(std::cos(th));
      }
    }
    return m;
  };
  Eigen::VectorXd w(3 * K);
  for (int j = 0; j < 3; ++j)
    for (Eigen::Index k = 0; k < K; ++k) w(K * j + k) = p[static_cast<std::size_t>(k)].weight(j);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(17);
  theta.head(15) = tb.truth;
  expect_close_matrix(*tb.bound, numerical_bound(forward, theta, w).topLeftCorner(15, 15), 1e-6);
}

TEST(ReducedTruth, RefusesWhatThePosesDoNotDefine) {
  const auto p = reduced_poses({Vec3::UnitZ(), Vec3::UnitX()});
  EXPECT_THROW(study::two_point_truth_bound(model::Deterministic{}, Vec3::Zero(), p, 2, g), Error);
  EXPECT_THROW(study::planar_four_truth_bound(model::Deterministic{}, Vec3::Zero(), p,
                                              {"k_x", "b_x", "alpha_x", "k_z", "b_z", "alpha_z"}, g),
               Error);
  const auto t = reduced_poses(calib::test::tumble(12));
  EXPECT_THROW(study::tumble_truth_bound(model::Deterministic{}, Vec3::Zero(), t, {"K1_1"}, g), Error);
  EXPECT_THROW(study::tumble_truth_bound(model::Deterministic{}, Vec3::Zero(), t, {"M00"}, g), Error);
}
