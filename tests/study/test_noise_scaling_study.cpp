// The noise method's orientation and temperature terms in a study, at the recoverability rows'
// settings (scripts/recoverability.tsv): seed_3d_dodecahedron with orientation_coeff 0.2 per g,
// thermal_chamber with temperature_coeff 0.002 per K. Truth equals the injected coefficients
// (the model holds: no filter, no quantization), the bound is the information's inverse, and
// at 2,000 trials the estimates meet it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "support/accuracy_targets.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::string kDir = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/";
constexpr double kNoiseDensity_mps2_rthz = 1000e-6 * 9.80665;  // seed_3d_dodecahedron
constexpr double kChamberDensity_mps2_rthz = 200e-6 * 9.80665;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "noise_scaling_study" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

study::Scenario orientation_scenario() {
  auto sc = study::load_scenario(kDir + "seed_3d_dodecahedron.yaml");
  sc.sensor.noise.noise_orientation_coeff = Vec3::Constant(0.2);
  sc.calibration.noise_terms.orientation = true;
  return sc;
}

study::Scenario temperature_scenario() {
  auto sc = study::load_scenario(kDir + "thermal_chamber.yaml");
  sc.sensor.noise.noise_temperature_coeff_per_K = Vec3::Constant(0.002);
  sc.calibration.noise_terms.temperature = true;
  return sc;
}

study::RunResult run(const study::Scenario& sc, const fs::path& out, int trials) {
  study::RunOptions o;
  o.trials = trials;
  o.threads = 2;
  o.out_dir = out.string();
  o.plots = false;
  o.methods = {"noise"};
  return study::run_study(sc, o);
}

TEST(NoiseScalingStudy, TruthIsTheInjectedCoefficientsAndTheBoundIsSet) {
  const auto r = run(orientation_scenario(), scratch("few_orientation"), 4);
  ASSERT_TRUE(r.complete);
  const auto& m = r.summary["methods"]["noise"];
  EXPECT_EQ(m["failures"], 0);
  for (const char* ax : {"x", "y", "z"}) {
    const auto& u = m["parameters"][std::string("Nu_") + ax];
    const auto& n = m["parameters"][std::string("N_") + ax];
    EXPECT_NEAR(u["truth_mean"].get<double>(), 0.2, 1e-9) << ax;
    EXPECT_NEAR(n["truth_mean"].get<double>(), kNoiseDensity_mps2_rthz, 1e-12) << ax;
    // About 0.024 per g: log σ per interval has sd 1/√(2ν) ≈ 0.033, over ~21 intervals whose
    // |u| have an sd of about 0.3 g.
    EXPECT_GT(u["crlb_sd"].get<double>(), 0.012) << ax;
    EXPECT_LT(u["crlb_sd"].get<double>(), 0.05) << ax;
  }
  EXPECT_FALSE(m["parameters"].contains("Nt_x"));

  const auto t = run(temperature_scenario(), scratch("few_temperature"), 4);
  ASSERT_TRUE(t.complete);
  const auto& mt = t.summary["methods"]["noise"];
  EXPECT_EQ(mt["failures"], 0);
  for (const char* ax : {"x", "y", "z"}) {
    EXPECT_NEAR(mt["parameters"][std::string("Nt_") + ax]["truth_mean"].get<double>(), 0.002, 1e-9) << ax;
    EXPECT_NEAR(mt["parameters"][std::string("N_") + ax]["truth_mean"].get<double>(),
                kChamberDensity_mps2_rthz, 1e-12)
        << ax;
    EXPECT_TRUE(mt["parameters"][std::string("Nt_") + ax]["crlb_sd"].is_number()) << ax;
  }
}

TEST(NoiseAccuracySlow, DodecahedronOrientationCoefficientMeetsTheBound) {
  const int N = 2000;
  const auto r = run(orientation_scenario(), scratch("accuracy_orientation"), N);
  ASSERT_TRUE(r.complete);
  accelbench::test::expect_on_target(r.summary["methods"]["noise"],
                                     {"N_x", "N_y", "N_z", "Nu_x", "Nu_y", "Nu_z"}, N);
}

TEST(NoiseAccuracySlow, ThermalChamberTemperatureCoefficientMeetsTheBound) {
  const int N = 2000;
  const auto r = run(temperature_scenario(), scratch("accuracy_temperature"), N);
  ASSERT_TRUE(r.complete);
  accelbench::test::expect_on_target(r.summary["methods"]["noise"],
                                     {"N_x", "N_y", "N_z", "Nt_x", "Nt_y", "Nt_z"}, N);
}

}  // namespace
