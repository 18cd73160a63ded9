// Scenario loader: --set overrides applied to the YAML tree (key_path.cpp), then the sections
// read in order through the schema (schema.hpp, read_*.cpp), then the sensor validated.
#include "accelbench/study/scenario/loader.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "accelbench/study/scenario/key_path.hpp"
#include "apply_override.hpp"
#include "schema.hpp"
#include "sections.hpp"

namespace accelbench::study {
namespace {

using namespace schema;
using namespace sections;

YAML::Node parse_yaml(const std::string& yaml_text, const std::string& source_name) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ", col " +
                std::to_string(e.mark.column + 1) + "): " + e.msg);
  }
}

Scenario load_from_node(YAML::Node root, const std::string& source,
                        const std::vector<std::string>& set_overrides) {
  LoadContext ctx;
  ctx.file = source;
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw Error(source + ": expected a scenario (a map of keys at the top level), got " + scalar_text(root));
  for (const auto& expr : set_overrides) {
    const SetOverride o = parse_set_override(expr);
    apply_override(root, o);
    ctx.overrides[o.path] = o.expression;
  }

  Scenario sc;
  sc.source_file = source;
  json out = json::object();
  MapReader top(ctx, root, "", out);
  // Every section is known up front, so a misspelt one ("schedul:") is reported as an unknown
  // key with its nearest name before a section reader could call its real name missing.
  top.declare({"name", "description", "seed", "gravity_mps2", "rig", "mounting", "schedule", "sensor",
               "calibration", "montecarlo"});
  top.finish();
  if (!top.has("name"))
    throw Error(source + ": missing required key 'name' (a short identifier of the scenario)");
  sc.name = top.string("name", "");
  if (sc.name.empty()) top.fail("name", "expected a non-empty name");
  sc.description = top.string("description", "");
  sc.seed = top.uint64("seed", 1);
  sc.rig.gravity_mps2 = top.number("gravity_mps2", units::kStandardGravity_mps2, Range::closed(1.0, 30.0));
  read_rig(ctx, top.node("rig"), out["rig"], sc.rig);
  read_mounting(ctx, top.node("mounting"), out["mounting"], sc.rig, sc.sensor.det);
  read_schedule(ctx, top.node("schedule"), out["schedule"], sc.schedule);
  read_sensor(ctx, top.node("sensor"), out["sensor"], sc.sensor, sc.rig);
  read_calibration(ctx, top.node("calibration"), out["calibration"], sc.calibration, sc.schedule);
  {
    // Coloured noise (bias instability, random walk, anti-alias filter, quantization): the default
    // methods are the GLS fits, which use the noise model (docs/calibration.md).
    const YAML::Node cal = top.node("calibration");
    if (noise_is_coloured(sc.sensor) && !(cal && cal.IsMap() && cal["methods"])) {
      sc.calibration.methods = {"known_pose_gls", "orientation_free_gls"};
      out["calibration"]["methods"] = sc.calibration.methods;
    }
  }
  read_montecarlo(ctx, top.node("montecarlo"), out["montecarlo"], sc.montecarlo);
  top.finish();
  try {
    sc.sensor.validate(sc.rig.physics_rate_hz);
  } catch (const Error& e) {
    throw Error(source + ": sensor: " + e.what());
  }
  sc.resolved = std::move(out);
  return sc;
}

}  // namespace

bool noise_is_coloured(const model::SensorParams& s) {
  const auto any = [](const Vec3& v) { return (v.array() != 0.0).any(); };
  return any(s.noise.bias_instability_mps2) || any(s.noise.random_walk_mps3_rthz) ||
         s.acq.antialias_order > 0 || s.acq.resolution_mps2 > 0.0;
}

void check_trial_count(long long trials, const std::string& what) {
  if (trials < 1 || trials > kMaxTrials)
    throw Error(what + " " + std::to_string(trials) + " out of range: expected an integer in [1, " +
                std::to_string(kMaxTrials) + "] (the bounds of montecarlo.trials)");
}

Scenario load_scenario_text(const std::string& yaml_text, const std::string& source_name,
                            const std::vector<std::string>& set_overrides) {
  const YAML::Node root = parse_yaml(yaml_text, source_name);
  try {
    return load_from_node(root, source_name, set_overrides);
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ": (line " + std::to_string(e.mark.line + 1) + ", col " +
                std::to_string(e.mark.column + 1) + "): " + e.msg);
  }
}

std::string read_scenario_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read scenario file '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides) {
  return load_scenario_text(read_scenario_text(path), path, set_overrides);
}

std::string scenario_text_with_poses(const std::string& yaml_text, const std::string& source_name,
                                     const std::vector<std::string>& set_overrides,
                                     const std::vector<sim::PoseSpec>& poses,
                                     const std::string& description) {
  YAML::Node root = parse_yaml(yaml_text, source_name);
  // Loading first checks the text and the overrides, with the loader's messages.
  (void)load_scenario_text(yaml_text, source_name, set_overrides);
  try {
    for (const auto& expr : set_overrides) apply_override(root, parse_set_override(expr));
    YAML::Node schedule = root["schedule"];
    for (const char* key : {"preset", "poses", "dwell_s", "spins", "tumble_axis"}) schedule.remove(key);
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& p : poses) {
      if (!p.dwell_s) throw Error("scenario_text_with_poses: a pose without its dwell_s");
      YAML::Node pose(YAML::NodeType::Map);
      YAML::Node up(YAML::NodeType::Sequence);
      up.SetStyle(YAML::EmitterStyle::Flow);
      for (int i = 0; i < 3; ++i) up.push_back(fmt::format("{:.9f}", p.up_B(i)));
      pose["up"] = up;
      pose["dwell_s"] = fmt::format("{:.3f}", *p.dwell_s);
      pose.SetStyle(YAML::EmitterStyle::Flow);
      list.push_back(pose);
    }
    schedule["poses"] = list;
    if (!description.empty()) root["description"] = description;
    YAML::Emitter out;
    out << root;
    return std::string(out.c_str()) + "\n";
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ": (line " + std::to_string(e.mark.line + 1) + ", col " +
                std::to_string(e.mark.column + 1) + "): " + e.msg);
  }
}

}  // namespace accelbench::study
