#include "accelbench/study/scenario/draws.hpp"

#include "accelbench/model/misalignment.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::study {
namespace {

constexpr double g0 = units::kStandardGravity_mps2;

const std::vector<Drawable>& drawables() {
  static const std::vector<Drawable> d = [] {
    std::vector<Drawable> v;
    auto add3 = [&](const std::string& key, double to_si, std::function<Vec3&(model::SensorParams&)> get) {
      v.push_back({key, 3, to_si, [get](model::SensorParams& p, int i, double x) { get(p)(i) = x; }});
    };
    add3("sensor.bias_mg", units::kMilliG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.det.K0_mps2; });
    // Scale and angles live together in M_dev: take it apart, set one, put it back.
    v.push_back({"sensor.scale_ppm", 3, 1e-6, [](model::SensorParams& p, int i, double x) {
                   Vec3 s;
                   model::AngleVector a;
                   model::angles_from_M_dev(p.det.M_dev, s, a);
                   s(i) = x;
                   p.det.M_dev = model::M_dev_from_angles(s, a);
                 }});
    v.push_back({"sensor.misalignment_deg", 6, units::kDegToRad, [](model::SensorParams& p, int i, double x) {
                   Vec3 s;
                   model::AngleVector a;
                   model::angles_from_M_dev(p.det.M_dev, s, a);
                   a(i) = x;
                   p.det.M_dev = model::M_dev_from_angles(s, a);
                 }});
    add3("sensor.asymmetry_ppm", 1e-6, [](model::SensorParams& p) -> Vec3& { return p.det.dK1_asym; });
    add3("sensor.k2_ug_per_g2", 1e-6 / g0, [](model::SensorParams& p) -> Vec3& { return p.det.K2_per_mps2; });
    add3("sensor.k3_ug_per_g3", 1e-6 / (g0 * g0),
         [](model::SensorParams& p) -> Vec3& { return p.det.K3_per_mps2sq; });
    add3("sensor.kip_ug_per_g2", 1e-6 / g0,
         [](model::SensorParams& p) -> Vec3& { return p.det.Kip_per_mps2; });
    add3("sensor.kio_ug_per_g2", 1e-6 / g0,
         [](model::SensorParams& p) -> Vec3& { return p.det.Kio_per_mps2; });
    add3("sensor.tb_mg_per_c", units::kMilliG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.det.TB_mps2_per_K; });
    add3("sensor.tsf_ppm_per_c", 1e-6, [](model::SensorParams& p) -> Vec3& { return p.det.TSF_per_K; });
    add3("mounting.rotvec_deg", units::kDegToRad,
         [](model::SensorParams& p) -> Vec3& { return p.det.C_SB_rotvec_rad; });
    add3("sensor.noise.noise_density_ug_rthz", units::kMicroG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.noise.noise_density_mps2_rthz; });
    add3("sensor.noise.random_walk_ug_per_s_rthz", units::kMicroG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.noise.random_walk_mps3_rthz; });
    add3("sensor.noise.turn_on_bias_mg", units::kMilliG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.noise.turn_on_bias_sd_mps2; });
    return v;
  }();
  return d;
}

}  // namespace

const Drawable* find_drawable(std::string_view key) {
  const Drawable* found = nullptr;
  for (const auto& d : drawables())
    if (d.key == key) found = &d;
  return found;
}

std::vector<std::string> drawable_keys() {
  std::vector<std::string> k;
  for (const auto& d : drawables()) k.push_back(d.key);
  return k;
}

model::SensorParams sensor_for_trial(const Scenario& scenario, std::uint64_t trial) {
  model::SensorParams p = scenario.sensor;
  for (const auto& d : scenario.montecarlo.draws) {
    double v = d.a;
    if (d.kind == ParamDraw::Kind::normal) {
      model::RandomStream rs(scenario.seed, trial, "draw:" + d.key);
      v = d.a + d.b * rs.normal();
    } else if (d.kind == ParamDraw::Kind::uniform) {
      model::RandomStream rs(scenario.seed, trial, "draw:" + d.key);
      v = d.a + (d.b - d.a) * rs.uniform();
    }
    if (d.apply) d.apply(p, v);
  }
  return p;
}

}  // namespace accelbench::study
