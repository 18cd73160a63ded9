// Honest uncertainty and disturbed poses: goodness of fit, scaled covariance, per-interval
// checks, influence, conditioning, exclusion and robust losses, and the Jacobians behind them.
#include <ceres/ceres.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/diagnostics.hpp"
#include "accelbench/calib/residuals.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

const double kSigma = 1e-3 * kG;  // per sample
const int kN = 500;
const double kSigmaMean = kSigma / std::sqrt(kN);

model::LinearCalibration truth() { return model::linear_part(test::linear_sensor()); }

// χ²/dof within 4 of its SE √(2/dof) of 1.
void expect_consistent(const Estimate& e) {
  EXPECT_NEAR(e.chi2_per_dof, 1.0, 4 * std::sqrt(2.0 / e.dof)) << e.method;
  EXPECT_FALSE(e.misfit);
}

TEST(Misfit, NonlinearityIsFlaggedAndTheCovarianceScaled) {
  // A second-order term the linear model lacks: m_i += K2_i f_i², 0.3-1 mg at 1 g against a
  // noise of the mean of 0.04 mg.
  const auto lin = truth();
  const Vec3 K2(1e-4, -6e-5, 8e-5);  // 1/(m/s²)
  const auto model = [&](const Vec3& f) { return Vec3(lin.forward(f) + K2.cwiseProduct(f.cwiseAbs2())); };
  const CalibInput in =
      test::noisy_table(model, test::dodecahedron(), Vec3::Constant(kSigma), kN, 61, 0, true);
  const Estimate e = known_pose(in);
  EXPECT_GT(e.chi2_per_dof, 10.0);
  EXPECT_LT(e.chi2_p_value, kMisfitP);
  EXPECT_TRUE(e.misfit);
  EXPECT_EQ(e.primary, CovarianceKind::scaled);
  // The scaled covariance is the white one times χ²/dof; both are kept.
  const Eigen::VectorXd ratio = e.primary_std_errors().cwiseQuotient(e.std_errors());
  for (int j = 0; j < 12; ++j)
    EXPECT_NEAR(ratio(j), std::sqrt(e.chi2_per_dof), 1e-12 * std::sqrt(e.chi2_per_dof));
  EXPECT_NEAR(e.covariance_factor(), e.chi2_per_dof, 1e-12 * e.chi2_per_dof);
  // The cause named: the second-order score test is significant, the drift test is not.
  ASSERT_EQ(e.diagnostics.misfit_tests.size(), 2u);
  for (const auto& t : e.diagnostics.misfit_tests)
    EXPECT_EQ(t.significant, t.term == "second_order") << t.term;
  EXPECT_THAT(e.diagnostics.notes, Contains(HasSubstr("nonlinearity or cross-coupling")));
  EXPECT_THAT(e.diagnostics.notes, Contains(HasSubstr("far above the noise floor")));
  // The recorded outputs of the method are unchanged: the notes of the method say nothing new.
  EXPECT_THAT(e.notes, ::testing::Not(Contains(HasSubstr("chi2"))));
  // The largest residuals of a systematic misfit are not called disturbed poses, and the
  // exclusion re-fit leaves them in.
  EXPECT_THAT(e.diagnostics.notes, ::testing::Not(Contains(HasSubstr("a disturbed pose"))));
  if (!e.diagnostics.flagged.empty()) {
    EXPECT_THAT(e.diagnostics.notes, Contains(HasSubstr("the misfit is systematic")));
  }
  CalibInput x = in;
  x.exclude_flagged = true;
  const Estimate ex = known_pose(x);
  EXPECT_TRUE(ex.diagnostics.excluded_poses.empty());
  for (Eigen::Index j = 0; j < 12; ++j) EXPECT_EQ(ex.values(j), e.values(j));
}

TEST(Misfit, DriftIsNamed) {
  // The bias drifts by 0.5 mg per 100 s over a 200 s recording (a pose every 10 s).
  const auto lin = truth();
  // The Fibonacci directions run from +z to −z: visited in that order, time would be a function
  // of u_z and a drift would fold into the ellipsoid's shape, so they are visited shuffled.
  const auto fib = test::fibonacci(20);
  const int order[20] = {7, 15, 2, 11, 19, 0, 13, 5, 17, 9, 3, 16, 8, 1, 12, 18, 6, 14, 4, 10};
  std::vector<Vec3> dirs;
  for (int i : order) dirs.push_back(fib[static_cast<std::size_t>(i)]);
  CalibInput in = test::noisy_table(lin, dirs, kSigma, kN, 62, 0, false);
  for (auto& p : in.poses) p.mean_mps2 += Vec3(1, -0.6, 0.8) * (5e-6 * kG) * units::ns_to_s(*p.t_ns);
  const Estimate e = orientation_free(in);
  ASSERT_TRUE(e.misfit) << e.chi2_per_dof;
  bool drift = false;
  for (const auto& t : e.diagnostics.misfit_tests) drift = drift || (t.term == "drift" && t.significant);
  EXPECT_TRUE(drift);
  EXPECT_THAT(e.diagnostics.notes, Contains(HasSubstr("drift")));
}

TEST(Misfit, ConsistentDataAreNotFlagged) {
  // Over 200 seeded tables of a linear sensor: mean χ²/dof 1 (SE √(2/(dof T))), p-values
  // uniform (mean 1/2, SE √(1/(12 T))), misfit at most 3 times (rate 1e-3: P(≥ 4) < 1e-4),
  // any interval flagged at most 8 times (family rate 1 %: P(≥ 9) ≈ 1e-4).
  const int T = 200;
  for (const std::string method : {"known_pose", "orientation_free"}) {
    double mean = 0.0, mean_p = 0.0;
    int misfit = 0, flagged = 0, dof = 0;
    for (int t = 0; t < T; ++t) {
      const Estimate e =
          estimate(method, test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 63,
                                             static_cast<std::uint64_t>(t), method == "known_pose"));
      mean += e.chi2_per_dof / T;
      mean_p += e.chi2_p_value / T;
      misfit += e.misfit;
      flagged += !e.diagnostics.flagged.empty();
      dof = e.dof;
      EXPECT_FALSE(e.diagnostics.ill_conditioned);
    }
    EXPECT_NEAR(mean, 1.0, 4 * std::sqrt(2.0 / (dof * T))) << method;
    EXPECT_NEAR(mean_p, 0.5, 4 * std::sqrt(1.0 / (12.0 * T))) << method;
    EXPECT_LE(misfit, 3) << method;
    EXPECT_LE(flagged, 8) << method;
  }
}

TEST(Misfit, AFitFarBetterThanTheNoiseSaysSoAndScalesNothing) {
  // The intervals' sd four times their noise (motion within the dwells): χ²/dof ≈ 1/16, far in
  // the lower tail; the note says the standard errors are pessimistic, nothing is scaled, and the
  // estimate is the one of the honest table.
  for (const std::string method : {"known_pose", "orientation_free"}) {
    const CalibInput honest =
        test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 64, 0, method == "known_pose");
    CalibInput inflated = honest;
    for (auto& p : inflated.poses) p.sd_mps2 *= 4.0;
    const Estimate a = estimate(method, honest), b = estimate(method, inflated);
    EXPECT_NEAR(b.chi2_per_dof, a.chi2_per_dof / 16.0, 1e-9 * a.chi2_per_dof) << method;
    EXPECT_FALSE(b.misfit);
    EXPECT_EQ(b.primary, CovarianceKind::white);
    EXPECT_THAT(b.notes, Contains(HasSubstr("far below 1"))) << method;
    EXPECT_THAT(a.notes, Not(Contains(HasSubstr("far below 1")))) << method;
    EXPECT_TRUE(b.values.isApprox(a.values, 1e-9)) << method;
  }
  // Consistent tables: the note's rate is 1e-3, so at most 3 of 200 (P(≥ 4) < 1e-4).
  int notes = 0;
  for (int t = 0; t < 200; ++t) {
    const Estimate e = estimate("known_pose", test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 63,
                                                                static_cast<std::uint64_t>(t), true));
    notes += std::any_of(e.notes.begin(), e.notes.end(),
                         [](const std::string& n) { return n.find("far below 1") != std::string::npos; });
  }
  EXPECT_LE(notes, 3);
}

// A table with pose k displaced by 20 σ of its mean: along x with known directions, along the
// radius (the only component an unknown direction does not absorb) without.
CalibInput displaced(bool with_up, std::size_t k, std::uint64_t seed) {
  const auto lin = truth();
  CalibInput in = test::noisy_table(lin, test::dodecahedron(), kSigma, kN, seed, 0, with_up);
  const Vec3 radial = (in.poses[k].mean_mps2 - lin.b_mps2).normalized();
  in.poses[k].mean_mps2 += 20 * kSigmaMean * (with_up ? Vec3::UnitX() : radial);
  return in;
}

TEST(DisturbedPose, FlaggedAndItsExclusionRestoresTheFit) {
  for (const std::string method : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(method);
    const bool with_up = method == "known_pose";
    CalibInput in = displaced(with_up, 7, 64);
    const Estimate e = estimate(method, in);
    EXPECT_EQ(e.diagnostics.flagged, std::vector<std::size_t>{7});
    EXPECT_TRUE(e.misfit);
    EXPECT_GT(e.diagnostics.intervals[7].z, 10.0);
    EXPECT_THAT(e.diagnostics.notes, Contains(HasSubstr("a disturbed pose: interval(s) 7")));
    in.exclude_flagged = true;
    const Estimate x = estimate(method, in);
    EXPECT_EQ(x.diagnostics.excluded_poses, std::vector<std::size_t>{7});
    expect_consistent(x);
    EXPECT_TRUE(x.diagnostics.flagged.empty());
    // z is the normal deviate of the same tail: with one dof T = z² (p = 2 Q(√T)), down to the
    // far tail of the displaced pose (T ≈ 400, p ≈ 1e-88): checks the χ² and normal tails.
    for (const auto& ic : e.diagnostics.intervals) {
      if (ic.dof != 1) continue;
      EXPECT_NEAR(ic.z, std::sqrt(ic.statistic), 1e-8 * std::max(1.0, ic.z)) << ic.pose;
    }
    EXPECT_THAT(x.diagnostics.notes,
                Contains(AllOf(HasSubstr("excluded pose(s) 7"), HasSubstr("re-fitted"))));
    // The re-fit is the fit of the other poses; its pose indices are the input's.
    const Estimate other = estimate(method, [&] {
      CalibInput o = in;
      o.exclude_flagged = false;
      o.poses.erase(o.poses.begin() + 7);
      return o;
    }());
    for (Eigen::Index j = 0; j < x.values.size(); ++j) EXPECT_EQ(x.values(j), other.values(j));
    EXPECT_EQ(x.diagnostics.intervals.back().pose, in.poses.size() - 1);
  }
}

TEST(DisturbedPose, RobustLossDownweightsIt) {
  for (const auto loss : {RobustLoss::huber, RobustLoss::cauchy}) {
    for (const std::string method : {"known_pose", "orientation_free"}) {
      SCOPED_TRACE(method);
      const bool with_up = method == "known_pose";
      CalibInput in = displaced(with_up, 7, 65);
      const Estimate plain = estimate(method, in);
      in.robust_loss = loss;
      const Estimate r = estimate(method, in);
      ASSERT_EQ(r.diagnostics.robust_weight.size(), in.poses.size());
      EXPECT_LT(r.diagnostics.robust_weight[7], 0.3);
      // The others keep (nearly) full weight: Huber's is 1 within 3 σ, Cauchy's 1/(1 + s/9) < 1
      // for every residual, 0.8 at a typical one.
      double others = 0.0;
      for (std::size_t k = 0; k < in.poses.size(); ++k) {
        if (k == 7) continue;
        EXPECT_GT(r.diagnostics.robust_weight[k], 0.4) << k;
        others += r.diagnostics.robust_weight[k] / static_cast<double>(in.poses.size() - 1);
      }
      EXPECT_GT(others, loss == RobustLoss::huber ? 0.95 : 0.7);
      EXPECT_THAT(r.diagnostics.notes, Contains(AllOf(HasSubstr("robust loss"), HasSubstr("7 (weight"))));
      // Closer to the fit without the disturbed pose than the plain fit is, in its own SE.
      CalibInput clean = in;
      clean.robust_loss = RobustLoss::none;
      clean.poses.erase(clean.poses.begin() + 7);
      const Estimate ref = estimate(method, clean);
      const Eigen::VectorXd se = ref.std_errors();
      EXPECT_LT((r.values - ref.values).cwiseQuotient(se).norm(),
                0.5 * (plain.values - ref.values).cwiseQuotient(se).norm());
    }
  }
}

TEST(IntervalChecks, KnownPoseIsExactlyTheDeletionAndLeaveOneOut) {
  // For a linear model T_k is the drop of χ² when pose k is deleted and the leave-one-out error
  // is (I − H_kk)⁻¹ r_k: both exact (nothing flagged, so every T_k is against the full fit).
  const CalibInput in = test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 66, 0, true);
  const Estimate e = known_pose(in);
  ASSERT_TRUE(e.diagnostics.flagged.empty());
  const LeaveOneOut loo = leave_one_pose_out("known_pose", in);
  ASSERT_EQ(loo.poses.size(), in.poses.size());
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    CalibInput sub = in;
    sub.poses.erase(sub.poses.begin() + static_cast<std::ptrdiff_t>(k));
    const Estimate ek = known_pose(sub);
    const IntervalCheck& ic = e.diagnostics.intervals[k];
    EXPECT_EQ(ic.dof, 3);
    EXPECT_NEAR(ic.statistic, e.chi2 - ek.chi2, 1e-7 * e.chi2) << k;
    EXPECT_NEAR(ic.loo_error_sigma, loo.poses[k].error_norm_sigma, 1e-7 * std::max(1.0, ic.loo_error_sigma))
        << k;
  }
  // The change of θ without pose k is −C X_kᵀ (I − H_kk)⁻¹ r_k, exact for a linear model: the
  // largest, in primary SE, against the re-fits, here with a displaced pose.
  const CalibInput d = displaced(true, 3, 66);
  const Estimate ed = known_pose(d);
  for (std::size_t k = 0; k < d.poses.size(); ++k) {
    CalibInput sub = d;
    sub.poses.erase(sub.poses.begin() + static_cast<std::ptrdiff_t>(k));
    const Eigen::VectorXd change =
        (known_pose(sub).values - ed.values).cwiseQuotient(ed.primary_std_errors());
    Eigen::Index j;
    const double largest = change.cwiseAbs().maxCoeff(&j);
    const IntervalCheck& ic = ed.diagnostics.intervals[k];
    EXPECT_NEAR(std::abs(ic.max_change_se), largest, 1e-6 * largest) << k;
    EXPECT_EQ(ic.max_change_parameter, ed.names[static_cast<std::size_t>(j)]) << k;
  }
  EXPECT_GT(std::abs(ed.diagnostics.intervals[3].max_change_se),
            std::abs(ed.diagnostics.intervals[0].max_change_se));
  // Listed as influential beyond 3 SE in the white SE of a consistent fit: the same pose
  // displaced by 6 σ (no significant misfit, so the white SE is primary).
  CalibInput six = test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 66, 0, true);
  six.poses[3].mean_mps2 += 6 * kSigmaMean * Vec3::UnitX();
  const Estimate e6 = known_pose(six);
  bool listed = false;
  for (const auto& inf : e6.diagnostics.influential)
    listed = listed || (inf.pose == 3 && std::abs(inf.change_se) > kInfluenceSe && !inf.undetermined_without);
  EXPECT_EQ(listed, std::abs(e6.diagnostics.intervals[3].max_change_se) > kInfluenceSe);
}

TEST(IntervalChecks, OrientationFreeMatchesTheRefitsToFirstOrder) {
  const CalibInput in = test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 67, 0, false);
  const Estimate e = orientation_free(in);
  const LeaveOneOut loo = leave_one_pose_out("orientation_free", in);
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    const IntervalCheck& ic = e.diagnostics.intervals[k];
    EXPECT_EQ(ic.dof, 1);  // only the radius is checked
    CalibInput sub = in;
    sub.poses.erase(sub.poses.begin() + static_cast<std::ptrdiff_t>(k));
    const Estimate ek = orientation_free(sub);
    // Second-order terms are of the relative size σ_mean/g ≈ 5e-5 per σ of residual.
    EXPECT_NEAR(ic.statistic, e.chi2 - ek.chi2, 1e-2 * std::max(1.0, ic.statistic)) << k;
    EXPECT_NEAR(ic.loo_error_sigma, loo.poses[k].error_norm_sigma, 1e-2 * std::max(1.0, ic.loo_error_sigma))
        << k;
  }
}

TEST(IntervalChecks, LeverageEqualsTheFullHatMatrix) {
  // The blockwise leverage (direction projected out, Schur complement) against the hat matrix of
  // the full numerical Jacobian over (U, b) and two angles per pose.
  const auto dirs = test::fibonacci(15);
  const CalibInput in = test::noisy_table(truth(), dirs, kSigma, kN, 68, 0, false);
  const Estimate e = orientation_free(in);
  const Mat3 U = e.linear->M;
  const Vec3 b = e.linear->b_mps2;
  const auto K = static_cast<Eigen::Index>(dirs.size());
  const int idx[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  Eigen::VectorXd x(9 + 2 * K);
  for (int a = 0; a < 6; ++a) x(a) = U(idx[a][0], idx[a][1]);
  x.segment<3>(6) = b;
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& o = in.poses[static_cast<std::size_t>(k)];
    const Vec3 sw = (o.samples / o.sd_mps2.array().square()).sqrt().matrix();
    // The direction that fits the mean under (U, b) (Gauss–Newton in angles from U⁻¹(m − b)).
    Vec3 d = (U.inverse() * (o.mean_mps2 - b)).normalized();
    double th = std::acos(d.z()), ph = std::atan2(d.y(), d.x());
    for (int it = 0; it < 20; ++it) {
      const auto r = [&](double t, double p) {
        const Vec3 u(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
        return Vec3(sw.cwiseProduct(o.mean_mps2 - (kG * U * u + b)));
      };
      const double h = 1e-7;
      Eigen::Matrix<double, 3, 2> J;
      J.col(0) = (r(th + h, ph) - r(th - h, ph)) / (2 * h);
      J.col(1) = (r(th, ph + h) - r(th, ph - h)) / (2 * h);
      const Eigen::Vector2d step = -(J.transpose() * J).ldlt().solve(J.transpose() * r(th, ph));
      th += step(0);
      ph += step(1);
    }
    x(9 + 2 * k) = th;
    x(9 + 2 * k + 1) = ph;
  }
  auto residuals = [&](const Eigen::VectorXd& p) {
    Mat3 Up = Mat3::Zero();
    for (int a = 0; a < 6; ++a) Up(idx[a][0], idx[a][1]) = p(a);
    Eigen::VectorXd r(3 * K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const double th = p(9 + 2 * k), ph = p(9 + 2 * k + 1);
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const auto& o = in.poses[static_cast<std::size_t>(k)];
      const Vec3 sw = (o.samples / o.sd_mps2.array().square()).sqrt().matrix();
      r.segment<3>(3 * k) = sw.cwiseProduct(o.mean_mps2 - (kG * Up * u + p.segment<3>(6)));
    }
    return r;
  };
  Eigen::MatrixXd J(3 * K, x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (residuals(xp) - residuals(xm)) / (2 * h);
  }
  const Eigen::MatrixXd H = J * (J.transpose() * J).inverse() * J.transpose();
  const Eigen::VectorXd r = residuals(x);
  for (Eigen::Index k = 0; k < K; ++k) {
    const IntervalCheck& ic = e.diagnostics.intervals[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d Hkk = H.block<3, 3>(3 * k, 3 * k);
    EXPECT_NEAR(ic.leverage, Hkk.trace(), 1e-5) << k;
    // T = rᵀ (I − H_kk)⁺ r with the pseudo-inverse on the non-null part.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Eigen::Matrix3d::Identity() - Hkk);
    double T = 0.0;
    for (int a = 0; a < 3; ++a)
      if (es.eigenvalues()(a) > 1e-6)
        T += std::pow(es.eigenvectors().col(a).dot(r.segment<3>(3 * k)), 2) / es.eigenvalues()(a);
    EXPECT_NEAR(ic.statistic, T, 1e-4 * std::max(1.0, T)) << k;
  }
}

TEST(Conditioning, AParameterRestingOnOnePoseIsNamed) {
  // Eight poses in the xy plane and one 20° out of it: only that pose sees M_i2 apart from b_i.
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(std::cos(0.785 * k), std::sin(0.785 * k), 0.0);
  v.push_back(Vec3(std::cos(0.35), 0.0, std::sin(0.35)));
  const Estimate e = known_pose(test::noisy_table(truth(), v, kSigma, kN, 69, 0, true));
  std::vector<std::string> resting;
  for (const auto& inf : e.diagnostics.influential)
    if (inf.pose == 8 && inf.undetermined_without) resting.push_back(inf.parameter);
  EXPECT_THAT(resting, ::testing::IsSupersetOf({"M02", "M12", "M22"}));
  EXPECT_THAT(e.diagnostics.notes, Contains(AllOf(HasSubstr("M02"), HasSubstr("rest on pose 8"))));
  EXPECT_EQ(e.diagnostics.intervals[8].dof, 0);  // nothing of pose 8 is left to check
  // The dodecahedron is the best-conditioned design (κ = 1 with equal weights; the sample sd
  // of each interval makes them slightly unequal here) and nothing rests on one pose.
  const Estimate d = known_pose(test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, 69, 0, true));
  EXPECT_FALSE(d.diagnostics.ill_conditioned);
  EXPECT_LT(d.diagnostics.condition_number, 1.2);
  EXPECT_TRUE(d.diagnostics.influential.empty());
}

TEST(Conditioning, CorrelatedParametersAreFlagged) {
  // Directions within 15° of +z: u_z ≈ 1 for every pose, so M_i2 trades with b_i.
  std::vector<Vec3> v = {Vec3::UnitZ()};
  for (int k = 0; k < 11; ++k)
    v.push_back(
        Vec3(std::sin(0.26) * std::cos(0.571 * k), std::sin(0.26) * std::sin(0.571 * k), std::cos(0.26)));
  const Estimate e = known_pose(test::noisy_table(truth(), v, kSigma, kN, 72, 0, true));
  EXPECT_TRUE(e.diagnostics.ill_conditioned);
  EXPECT_GT(e.diagnostics.condition_number, kConditionLimit);
  EXPECT_GT(e.diagnostics.inflation(e.index("M22")), kInflationLimit);
  EXPECT_GT(e.diagnostics.inflation(e.index("b2")), kInflationLimit);
  EXPECT_THAT(e.diagnostics.notes,
              Contains(AllOf(HasSubstr("ill-conditioned"), HasSubstr("M22"), HasSubstr("b2"))));
}

TEST(Diagnostics, NoiseFromResidualsHasNoGoodnessOfFit) {
  CalibInput in = displaced(true, 4, 70);
  in.noise_from_residuals = true;
  const Estimate e = known_pose(in);
  EXPECT_TRUE(std::isnan(e.chi2_per_dof));
  EXPECT_FALSE(e.misfit);
  EXPECT_EQ(e.primary, CovarianceKind::white);
  EXPECT_EQ(e.diagnostics.noise, "from the residuals");
}

// With the noise estimated from the residuals, a pose displaced by 20 σ of its mean inflates the
// noise it is measured with; it is tested against the noise estimated without it (F, not χ²).
// Over 400 seeds it is flagged in 357 (89 %; tested against the pooled noise, 128); at 80 % the
// bound is 5.7 binomial sd below. Without a displaced pose, any interval is flagged in 8 of
// 2,000 recordings; the family rate is meant to be at most 1 %, and 20 + 4 √20 = 38 allows its
// sampling error.
TEST(Diagnostics, NoiseFromResidualsFlagsADisplacedPoseAtItsFamilyRate) {
  int flagged = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    CalibInput in = displaced(true, 4, seed);
    in.noise_from_residuals = true;
    const auto& f = known_pose(in).diagnostics.flagged;
    flagged += std::find(f.begin(), f.end(), 4u) != f.end();
  }
  EXPECT_GE(flagged, 320) << "of 400";
  int false_alarms = 0;
  for (std::uint64_t seed = 1; seed <= 2000; ++seed) {
    CalibInput in = test::noisy_table(truth(), test::dodecahedron(), kSigma, kN, seed, 0, true);
    in.noise_from_residuals = true;
    in.diagnostics = true;
    false_alarms += !known_pose(in).diagnostics.flagged.empty();
  }
  EXPECT_LE(false_alarms, 38) << "of 2,000";
}

TEST(Diagnostics, CanBeSkippedWithoutChangingTheEstimate) {
  for (const std::string method : {"known_pose", "orientation_free", "orientation_free_gain"}) {
    CalibInput in = displaced(method == "known_pose", 7, 73);
    const Estimate full = estimate(method, in);
    in.diagnostics = false;
    const Estimate bare = estimate(method, in);
    EXPECT_TRUE(full.diagnostics.available) << method;
    EXPECT_FALSE(bare.diagnostics.available) << method;
    EXPECT_TRUE(bare.diagnostics.intervals.empty()) << method;
    for (Eigen::Index j = 0; j < full.values.size(); ++j) EXPECT_EQ(bare.values(j), full.values(j)) << method;
    EXPECT_EQ(bare.chi2_per_dof, full.chi2_per_dof) << method;
    EXPECT_EQ(bare.misfit, full.misfit) << method;
    EXPECT_EQ(bare.primary, full.primary) << method;
    // Exclusion needs the flags and computes them regardless (bias_gain does not fit this
    // non-orthogonal sensor: a systematic misfit, from which nothing is excluded).
    if (method == "orientation_free_gain") continue;
    in.exclude_flagged = true;
    EXPECT_EQ(estimate(method, in).diagnostics.excluded_poses, std::vector<std::size_t>{7}) << method;
  }
}

TEST(Jacobians, AnalyticMatchesAutomaticAndNumerical) {
  model::RandomStream rng(71, 0, "jacobians");
  Mat3 M;
  for (int a = 0; a < 9; ++a) M(a / 3, a % 3) = (a % 4 == 0 ? 1.0 : 0.0) + 0.05 * rng.normal();
  const Vec3 b(0.1, -0.2, 0.3), m(1.0, 2.0, 9.0), sw(30.0, 20.0, 25.0);
  const Vec3 u = Vec3(0.3, -0.4, 0.8).normalized();
  const MeanJacobians J = mean_jacobians(M, u, sw, kG);
  // Automatic differentiation of the functor (r = −p + const, so dr = −J).
  ceres::AutoDiffCostFunction<LinearMeanResidual, 3, 9, 3, 3> cost(new LinearMeanResidual(m, sw, kG));
  double Mv[9], bv[3] = {b(0), b(1), b(2)}, uv[3] = {u(0), u(1), u(2)};
  for (int a = 0; a < 9; ++a) Mv[a] = M(a / 3, a % 3);
  const double* params[3] = {Mv, bv, uv};
  double r[3];
  Eigen::Matrix<double, 3, 9, Eigen::RowMajor> dM;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> db, du;
  double* jac[3] = {dM.data(), db.data(), du.data()};
  ASSERT_TRUE(cost.Evaluate(params, r, jac));
  EXPECT_LT((dM + J.dM).norm(), 1e-12 * J.dM.norm());
  EXPECT_LT((db + J.db).norm(), 1e-12 * J.db.norm());
  EXPECT_LT((du + J.du).norm(), 1e-12 * J.du.norm());
  // Central differences of the triangular functor at an upper-triangular U.
  const Mat3 U = M.triangularView<Eigen::Upper>();
  const TriangularMeanResidual tri(m, sw, kG);
  const int upper[6] = {0, 1, 2, 4, 5, 8};
  double Uv[6];
  for (int a = 0; a < 6; ++a) Uv[a] = U(upper[a] / 3, upper[a] % 3);
  const MeanJacobians JU = mean_jacobians(U, u, sw, kG);
  for (int a = 0; a < 6; ++a) {
    double up[6], um[6], rp[3], rm[3];
    std::copy(Uv, Uv + 6, up);
    std::copy(Uv, Uv + 6, um);
    up[a] += 1e-6;
    um[a] -= 1e-6;
    tri(up, bv, uv, rp);
    tri(um, bv, uv, rm);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(-(rp[i] - rm[i]) / 2e-6, JU.dM(i, upper[a]), 1e-6 * JU.dM.norm());
  }
  for (int c = 0; c < 3; ++c) {
    double p[3] = {uv[0], uv[1], uv[2]}, q[3] = {uv[0], uv[1], uv[2]}, rp[3], rm[3];
    p[c] += 1e-7;
    q[c] -= 1e-7;
    tri(Uv, bv, p, rp);
    tri(Uv, bv, q, rm);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(-(rp[i] - rm[i]) / 2e-7, JU.du(i, c), 1e-5 * JU.du.norm());
  }
}

}  // namespace
}  // namespace accelbench::calib
