// Scenario loader: a schema walk over the YAML tree. Each map is read through a MapReader
// that records every key it asks for, so unknown keys (anything not asked for) are errors
// with the nearest known key suggested, and every value read is written to `resolved` in
// the file's units (defaults included), which makes `resolved` the complete scenario.
#include "accelbench/study/scenario/loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <functional>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/sys/text.hpp"

namespace accelbench::study {

using nlohmann::json;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// ---------------------------------------------------------------------------------------------
// Key paths, edit distance
// ---------------------------------------------------------------------------------------------

std::string key_path_string(const std::vector<KeyPathElement>& elements) {
  std::string s;
  for (const auto& e : elements) {
    if (e.is_index()) {
      s += "[" + std::to_string(e.index) + "]";
    } else {
      if (!s.empty()) s += ".";
      s += e.key;
    }
  }
  return s;
}

SetOverride parse_set_override(std::string_view expression) {
  SetOverride out;
  out.expression = std::string(expression);
  const auto fail = [&](std::size_t pos, const std::string& what) -> void {
    throw Error("--set '" + out.expression + "': " + what + " at character " + std::to_string(pos + 1) +
                " (expected key.path=value, keys [A-Za-z_][A-Za-z0-9_]* joined by '.', optional [N] indices)");
  };
  const std::size_t eq = expression.find('=');
  if (eq == std::string_view::npos) fail(expression.size(), "no '='");
  const std::string_view lhs = expression.substr(0, eq);
  out.value_text = std::string(expression.substr(eq + 1));
  if (lhs.empty()) fail(0, "empty key path");
  std::size_t i = 0;
  bool need_key = true;
  while (i < lhs.size()) {
    const char c = lhs[i];
    if (need_key) {
      if (!(std::isalpha(static_cast<unsigned char>(c)) || c == '_')) fail(i, std::string("unexpected '") + c + "'");
      std::size_t j = i;
      while (j < lhs.size() && (std::isalnum(static_cast<unsigned char>(lhs[j])) || lhs[j] == '_')) ++j;
      out.elements.push_back({std::string(lhs.substr(i, j - i)), 0});
      i = j;
      need_key = false;
    } else if (c == '.') {
      ++i;
      need_key = true;
      if (i == lhs.size()) fail(i, "key missing after '.'");
    } else if (c == '[') {
      std::size_t j = i + 1;
      std::size_t value = 0;
      if (j >= lhs.size() || !std::isdigit(static_cast<unsigned char>(lhs[j]))) fail(j, "index expected after '['");
      while (j < lhs.size() && std::isdigit(static_cast<unsigned char>(lhs[j]))) {
        if (value > 1'000'000) fail(j, "index too large");
        value = value * 10 + static_cast<std::size_t>(lhs[j] - '0');
        ++j;
      }
      if (j >= lhs.size() || lhs[j] != ']') fail(j, "']' expected");
      out.elements.push_back({std::string(), value});
      i = j + 1;
    } else {
      fail(i, std::string("unexpected '") + c + "'");
    }
  }
  if (need_key) fail(lhs.size(), "key missing");
  if (out.elements.front().is_index()) fail(0, "path starts with an index");
  out.path = key_path_string(out.elements);
  return out;
}

const std::vector<std::string>& known_method_names() {
  static const std::vector<std::string> names = {"two_point", "planar_four", "known_pose",
                                                 "orientation_free", "ieee1293_tumble", "pose_refine"};
  return names;
}

// ---------------------------------------------------------------------------------------------
// Misalignment angle form
// ---------------------------------------------------------------------------------------------

Mat3 M_dev_from_angles(const Vec3& scale, const Vec6& angles_rad) {
  // angle index of (i, j): xy=0 xz=1 yx=2 yz=3 zx=4 zy=5
  static const int idx[3][3] = {{-1, 0, 1}, {2, -1, 3}, {4, 5, -1}};
  Mat3 M_S;
  for (int i = 0; i < 3; ++i) {
    Vec3 n = Vec3::Zero();
    n(i) = 1.0;
    for (int j = 0; j < 3; ++j)
      if (j != i) n(j) = std::tan(angles_rad(idx[i][j]));
    M_S.row(i) = (1.0 + scale(i)) * n.normalized().transpose();
  }
  return M_S - Mat3::Identity();
}

void angles_from_M_dev(const Mat3& M_dev, Vec3& scale, Vec6& angles_rad) {
  static const int idx[3][3] = {{-1, 0, 1}, {2, -1, 3}, {4, 5, -1}};
  const Mat3 M_S = Mat3::Identity() + M_dev;
  for (int i = 0; i < 3; ++i) {
    const Vec3 r = M_S.row(i).transpose();
    scale(i) = r.norm() - 1.0;
    for (int j = 0; j < 3; ++j)
      if (j != i) angles_rad(idx[i][j]) = std::atan2(r(j), r(i));
  }
}

// ---------------------------------------------------------------------------------------------
// The reader
// ---------------------------------------------------------------------------------------------
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double g0 = units::kStandardGravity_mps2;

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, kInf, true, false}; }
  static Range nonneg() { return {0.0, kInf, false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }
  bool contains(double v) const {
    if (std::isnan(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const {
    auto num = [](double v) {
      std::ostringstream os;
      os << v;
      return os.str();
    };
    if (lo == -kInf && hi == kInf) return "a finite number";
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + num(lo);
    if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + num(hi);
    return std::string("in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  }
};

std::string fmt_num(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

/// Shared state of one load: file name and which paths came from --set.
struct LoadContext {
  std::string file;
  std::map<std::string, std::string> overrides;  // path -> expression

  /// Where a node is, for messages: "(line L, col C)" or "(from --set 'expr')".
  std::string where(const std::string& path, const YAML::Node& node) const {
    for (const auto& [p, expr] : overrides) {
      if (path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                        (path[p.size()] == '.' || path[p.size()] == '[')))
        return "(from --set '" + expr + "')";
    }
    if (node.IsDefined() && !node.Mark().is_null())
      return "(line " + std::to_string(node.Mark().line + 1) + ", col " + std::to_string(node.Mark().column + 1) + ")";
    return "";
  }
  [[noreturn]] void fail(const std::string& path, const YAML::Node& node, const std::string& what) const {
    std::string w = where(path, node);
    throw Error(file + ": " + path + (w.empty() ? "" : " " + w) + ": " + what);
  }
};

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  if (n.IsNull()) return "nothing (null)";
  return "an undefined value";
}

std::string join_path(const std::string& base, const std::string& key) { return base.empty() ? key : base + "." + key; }

double parse_number(const LoadContext& ctx, const std::string& path, const YAML::Node& n, const Range& r) {
  if (!n.IsScalar()) ctx.fail(path, n, "expected a number, got " + scalar_text(n));
  double v = 0.0;
  const std::string& s = n.Scalar();
  // yaml-cpp accepts "true" etc. for double in some versions; require a numeric spelling.
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  bool ok = !s.empty() && end == s.c_str() + s.size();
  if (!ok) {
    // YAML spellings of infinity
    if (s == ".inf" || s == ".Inf" || s == "+.inf") v = kInf, ok = true;
    else if (s == "-.inf" || s == "-.Inf") v = -kInf, ok = true;
  }
  if (!ok) ctx.fail(path, n, "expected a number, got " + scalar_text(n));
  if (!std::isfinite(v) && !(r.hi == kInf && v == kInf)) ctx.fail(path, n, "expected a finite number, got " + scalar_text(n));
  if (!r.contains(v)) ctx.fail(path, n, "value " + fmt_num(v) + " out of range: expected " + r.text());
  return v;
}

class MapReader {
 public:
  MapReader(const LoadContext& ctx, const YAML::Node& node, std::string path, json& out)
      : ctx_(ctx), node_(node), path_(std::move(path)), out_(out) {
    if (!out_.is_object()) out_ = json::object();
    if (!node_.IsDefined() || node_.IsNull()) return;
    if (!node_.IsMap()) ctx_.fail(path_.empty() ? "(top level)" : path_, node_, "expected a map of keys, got " + scalar_text(node_));
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!seen.insert(k).second) ctx_.fail(join_path(path_, k), kv.first, "duplicate key '" + k + "'");
    }
  }

  const std::string& path() const { return path_; }
  std::string sub(const std::string& key) const { return join_path(path_, key); }
  json& out() { return out_; }

  /// Declares keys read conditionally, so they are never reported as unknown.
  void declare(std::initializer_list<const char*> keys) {
    for (const char* k : keys) known_.emplace_back(k);
  }

  bool has(const std::string& key) {
    known_.push_back(key);
    if (!node_.IsMap()) return false;
    const YAML::Node n = node_[key];
    return n.IsDefined() && !n.IsNull();
  }
  YAML::Node node(const std::string& key) {
    known_.push_back(key);
    if (!node_.IsMap()) return YAML::Node();
    return node_[key];
  }

  double number(const std::string& key, double def, const Range& r = Range::any()) {
    double v = def;
    if (has(key)) v = parse_number(ctx_, sub(key), node_[key], r);
    out_[key] = v;
    return v;
  }
  std::optional<double> opt_number(const std::string& key, const Range& r = Range::any()) {
    if (!has(key)) return std::nullopt;
    const double v = parse_number(ctx_, sub(key), node_[key], r);
    out_[key] = v;
    return v;
  }
  long long integer(const std::string& key, long long def, long long lo, long long hi) {
    long long v = def;
    if (has(key)) {
      const YAML::Node n = node_[key];
      const double d = parse_number(ctx_, sub(key), n, Range::any());
      if (d != std::floor(d) || std::abs(d) > 9e15) ctx_.fail(sub(key), n, "expected an integer, got " + scalar_text(n));
      v = static_cast<long long>(d);
      if (v < lo || v > hi)
        ctx_.fail(sub(key), n, "value " + std::to_string(v) + " out of range: expected an integer in [" + std::to_string(lo) +
                                   ", " + std::to_string(hi) + "]");
    }
    out_[key] = v;
    return v;
  }
  std::uint64_t uint64(const std::string& key, std::uint64_t def) {
    std::uint64_t v = def;
    if (has(key)) {
      const YAML::Node n = node_[key];
      const std::string s = n.IsScalar() ? n.Scalar() : std::string();
      char* end = nullptr;
      errno = 0;
      const unsigned long long u = std::strtoull(s.c_str(), &end, 10);
      if (s.empty() || s[0] == '-' || end != s.c_str() + s.size() || errno == ERANGE)
        ctx_.fail(sub(key), n, "expected a non-negative integer (64 bit), got " + scalar_text(n));
      v = u;
    }
    out_[key] = v;
    return v;
  }
  bool boolean(const std::string& key, bool def) {
    bool v = def;
    if (has(key)) {
      const YAML::Node n = node_[key];
      const std::string s = n.IsScalar() ? n.Scalar() : std::string();
      if (s == "true" || s == "True" || s == "yes" || s == "on") v = true;
      else if (s == "false" || s == "False" || s == "no" || s == "off") v = false;
      else ctx_.fail(sub(key), n, "expected true or false, got " + scalar_text(n));
    }
    out_[key] = v;
    return v;
  }
  std::string string(const std::string& key, const std::string& def, const std::vector<std::string>& allowed = {}) {
    std::string v = def;
    if (has(key)) {
      const YAML::Node n = node_[key];
      if (!n.IsScalar()) ctx_.fail(sub(key), n, "expected a string, got " + scalar_text(n));
      v = n.Scalar();
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        const std::string near = nearest_key(v, allowed);
        ctx_.fail(sub(key), n, "unknown value '" + v + "': expected one of " + list + (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
    }
    out_[key] = v;
    return v;
  }
  /// Fixed-length list of numbers.
  std::vector<double> list(const std::string& key, std::size_t n_expected, const Range& r, const char* what) {
    const YAML::Node n = node_[key];
    return parse_list(sub(key), n, n_expected, r, what);
  }
  std::vector<double> parse_list(const std::string& path, const YAML::Node& n, std::size_t n_expected, const Range& r,
                                 const char* what) const {
    if (!n.IsSequence() || (n_expected > 0 && n.size() != n_expected))
      ctx_.fail(path, n, std::string("expected ") + what + ", got " + scalar_text(n));
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) v.push_back(parse_number(ctx_, path + "[" + std::to_string(i) + "]", n[i], r));
    return v;
  }
  /// A geometric 3-vector: a list of exactly 3 numbers.
  Vec3 vec3(const std::string& key, const Vec3& def, const Range& r = Range::any()) {
    Vec3 v = def;
    if (has(key)) {
      const auto l = list(key, 3, r, "a list of 3 numbers [x, y, z]");
      v = Vec3(l[0], l[1], l[2]);
    }
    out_[key] = {v(0), v(1), v(2)};
    return v;
  }
  /// A per-axis value: a scalar (same for x, y, z) or a list of 3.
  Vec3 per_axis(const std::string& key, double def, const Range& r = Range::any()) {
    Vec3 v = Vec3::Constant(def);
    if (has(key)) {
      const YAML::Node n = node_[key];
      if (n.IsScalar()) v = Vec3::Constant(parse_number(ctx_, sub(key), n, r));
      else if (n.IsSequence() && n.size() == 3) {
        const auto l = list(key, 3, r, "");
        v = Vec3(l[0], l[1], l[2]);
      } else
        ctx_.fail(sub(key), n, "expected a number or a list of 3 numbers [x, y, z], got " + scalar_text(n));
    }
    out_[key] = {v(0), v(1), v(2)};
    return v;
  }
  Mat3 mat3(const std::string& key, const Mat3& def) {
    Mat3 M = def;
    if (has(key)) {
      const YAML::Node n = node_[key];
      if (!n.IsSequence() || n.size() != 3) ctx_.fail(sub(key), n, "expected a 3x3 matrix [[..], [..], [..]], got " + scalar_text(n));
      for (std::size_t r = 0; r < 3; ++r) {
        const auto row = parse_list(sub(key) + "[" + std::to_string(r) + "]", n[r], 3, Range::any(), "a row of 3 numbers");
        for (int c = 0; c < 3; ++c) M(static_cast<int>(r), c) = row[static_cast<std::size_t>(c)];
      }
    }
    json j = json::array();
    for (int r = 0; r < 3; ++r) j.push_back({M(r, 0), M(r, 1), M(r, 2)});
    out_[key] = j;
    return M;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    ctx_.fail(sub(key), node_.IsMap() ? node_[key] : node_, what);
  }
  [[noreturn]] void fail_here(const std::string& what) const { ctx_.fail(path_.empty() ? "(top level)" : path_, node_, what); }

  /// Every key present must have been asked for.
  void finish() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
      const std::string near = nearest_key(k, known_);
      std::string w = ctx_.where(join_path(path_, k), kv.first);
      throw Error(ctx_.file + ": unknown key '" + k + "' at " + (path_.empty() ? "top level" : path_) + (w.empty() ? "" : " " + w) +
                  (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  }

 private:
  const LoadContext& ctx_;
  YAML::Node node_;
  std::string path_;
  json& out_;
  std::vector<std::string> known_;
};

// ---------------------------------------------------------------------------------------------
// Rotations
// ---------------------------------------------------------------------------------------------

Mat3 Rx(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Mat3 Ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

Vec3 rotvec_of(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

// ---------------------------------------------------------------------------------------------
// Sections
// ---------------------------------------------------------------------------------------------

int preset_pose_count(const std::string& preset) {
  if (preset == "flip_1d") return 2;
  if (preset == "planar_4") return 4;
  if (preset == "six_position") return 6;
  if (preset == "dodecahedron_20") return 20;
  if (preset == "icosahedron_12") return 12;
  static const std::regex re("^(tumble|fibonacci|random)_([0-9]{1,6})$");
  std::smatch m;
  if (std::regex_match(preset, m, re)) return std::stoi(m[2].str());
  return -1;
}

void read_rig(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig) {
  MapReader r(ctx, node, "rig", out);
  rig.type = r.string("type", "gimbal", {"gimbal", "free"});
  rig.physics_rate_hz = r.number("physics_rate_hz", 1000.0, Range::closed(10.0, 1e6));
  {
    MapReader c(ctx, r.node("controller"), "rig.controller", out["controller"]);
    rig.controller.bandwidth_hz = c.number("bandwidth_hz", 5.0, Range::positive());
    rig.controller.damping_ratio = c.number("damping_ratio", 1.0, Range::positive());
    rig.controller.torque_limit_Nm = c.number("torque_limit_nm", 50.0, Range::positive());
    rig.controller.friction_Nm = c.number("friction_nm", 0.0, Range::nonneg());
    rig.controller.integral = c.boolean("integral", true);
    rig.controller.gravity_feedforward = c.boolean("gravity_feedforward", true);
    if (rig.controller.bandwidth_hz >= rig.physics_rate_hz / 10.0)
      c.fail("bandwidth_hz", "controller bandwidth " + fmt_num(rig.controller.bandwidth_hz) + " Hz must be below a tenth of rig.physics_rate_hz (" +
                                 fmt_num(rig.physics_rate_hz) + " Hz) for a stable discrete controller");
    c.finish();
  }
  {
    MapReader p(ctx, r.node("payload"), "rig.payload", out["payload"]);
    rig.payload.mass_kg = p.number("mass_kg", 1.0, Range::positive());
    rig.payload.inertia_kgm2 = p.per_axis("inertia_kgm2", 0.01, Range::positive());
    rig.payload.com_offset_B_m = p.vec3("com_offset_m", Vec3::Zero());
    p.finish();
  }
  r.finish();
}

void read_mounting(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig, model::Deterministic& det) {
  MapReader r(ctx, node, "mounting", out);
  rig.lever_arm_B_m = r.vec3("lever_arm_m", Vec3::Zero());
  const bool rv = r.has("rotvec_deg"), rpy = r.has("rpy_deg");
  if (rv && rpy) r.fail("rpy_deg", "give the mounting rotation once: rotvec_deg or rpy_deg, not both");
  if (rpy) {
    const Vec3 a = r.vec3("rpy_deg", Vec3::Zero()) * units::kDegToRad;
    // C_SB = Rz(yaw) Ry(pitch) Rx(roll), rpy_deg = [roll, pitch, yaw]
    det.C_SB_rotvec_rad = rotvec_of(Rz(a(2)) * Ry(a(1)) * Rx(a(0)));
  } else {
    det.C_SB_rotvec_rad = r.vec3("rotvec_deg", Vec3::Zero()) * units::kDegToRad;
  }
  r.finish();
}

sim::PoseSpec read_pose(const LoadContext& ctx, const YAML::Node& node, const std::string& path, json& out) {
  MapReader r(ctx, node, path, out);
  if (!node.IsMap()) r.fail_here("expected a pose: a map with one of up, euler_zyx_deg, quaternion");
  const int forms = int(r.has("up")) + int(r.has("euler_zyx_deg")) + int(r.has("quaternion"));
  r.declare({"up", "euler_zyx_deg", "quaternion", "yaw_deg", "dwell_s"});
  if (forms != 1)
    r.fail_here(forms == 0 ? "a pose needs one of up (gravity direction in body axes), euler_zyx_deg or quaternion"
                           : "a pose takes exactly one of up, euler_zyx_deg, quaternion");
  sim::PoseSpec p;
  if (r.has("up")) {
    const Vec3 up = r.vec3("up", Vec3::UnitZ());
    if (std::abs(up.norm() - 1.0) > 0.01)
      r.fail("up", "expected a unit vector (gravity direction in body axes), got norm " + fmt_num(up.norm()));
    p.up_B = up.normalized();
    if (r.has("yaw_deg")) p.yaw_rad = r.number("yaw_deg", 0.0) * units::kDegToRad;
  } else {
    if (r.has("yaw_deg")) r.fail("yaw_deg", "yaw_deg only goes with up (euler_zyx_deg and quaternion carry their own yaw)");
    Mat3 R_WB;
    if (r.has("euler_zyx_deg")) {
      const Vec3 e = r.vec3("euler_zyx_deg", Vec3::Zero()) * units::kDegToRad;  // yaw, pitch, roll
      R_WB = Rz(e(0)) * Ry(e(1)) * Rx(e(2));
    } else {
      const auto q = r.list("quaternion", 4, Range::any(), "a quaternion [w, x, y, z] (q_WB)");
      Quat qq(q[0], q[1], q[2], q[3]);
      if (std::abs(qq.norm() - 1.0) > 0.01) r.fail("quaternion", "expected a unit quaternion, got norm " + fmt_num(qq.norm()));
      out["quaternion"] = q;
      R_WB = qq.normalized().toRotationMatrix();
    }
    p.up_B = R_WB.transpose() * Vec3::UnitZ();
    p.yaw_rad = std::atan2(R_WB(1, 0), R_WB(0, 0));
  }
  if (r.has("dwell_s")) p.dwell_s = r.number("dwell_s", 0.0, Range::positive());
  r.finish();
  return p;
}

void read_schedule(const LoadContext& ctx, const YAML::Node& node, json& out, sim::ScheduleSpec& s) {
  if (!node.IsDefined() || node.IsNull())
    throw Error(ctx.file + ": missing required key 'schedule' (a map with preset: NAME or poses: [...])");
  MapReader r(ctx, node, "schedule", out);
  const bool has_preset = r.has("preset"), has_poses = r.has("poses");
  if (has_preset && has_poses) r.fail("poses", "give either preset or poses, not both");
  if (!has_preset && !has_poses) r.fail_here("missing required key: preset (e.g. dodecahedron_20) or poses (an explicit list)");
  int n_poses = 0;
  if (has_preset) {
    s.preset = r.string("preset", "");
    n_poses = preset_pose_count(s.preset);
    if (n_poses < 0) {
      const std::vector<std::string> names = {"flip_1d", "planar_4", "six_position", "dodecahedron_20", "icosahedron_12",
                                              "tumble_N", "fibonacci_N", "random_N"};
      const std::string near = nearest_key(s.preset, names);
      r.fail("preset", "unknown preset '" + s.preset + "': expected one of flip_1d, planar_4, six_position, dodecahedron_20, "
                       "icosahedron_12, tumble_N, fibonacci_N, random_N (N a count)" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
    if (n_poses < 1) r.fail("preset", "a preset needs at least 1 pose");
  } else {
    const YAML::Node poses = r.node("poses");
    if (!poses.IsSequence() || poses.size() == 0) r.fail("poses", "expected a non-empty list of poses, got " + scalar_text(poses));
    json& jp = r.out()["poses"] = json::array();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      jp.push_back(json::object());
      s.poses.push_back(read_pose(ctx, poses[i], "schedule.poses[" + std::to_string(i) + "]", jp.back()));
    }
    n_poses = static_cast<int>(poses.size());
  }
  s.dwell_s = r.number("dwell_s", 5.0, Range::positive());
  s.transition_s = r.number("transition_s", 2.0, Range::positive());
  s.profile = r.string("profile", "minimum_jerk", {"minimum_jerk", "linear"});
  s.initial_rest_s = r.number("initial_rest_s", 2.0, Range::nonneg());
  s.positioning_error_deg_rms = r.number("positioning_error_deg", 0.0, Range::closed(0.0, 10.0));  // as sim::plan
  {
    const Vec3 ax = r.vec3("tumble_axis", Vec3::UnitY());
    if (ax.norm() < 1e-9) r.fail("tumble_axis", "expected a non-zero axis");
    s.tumble_axis_B = ax.normalized();
  }
  if (r.has("spins")) {
    const YAML::Node spins = r.node("spins");
    if (!spins.IsSequence()) r.fail("spins", "expected a list of spin segments, got " + scalar_text(spins));
    json& js = r.out()["spins"] = json::array();
    for (std::size_t i = 0; i < spins.size(); ++i) {
      js.push_back(json::object());
      MapReader sp(ctx, spins[i], "schedule.spins[" + std::to_string(i) + "]", js.back());
      sim::SpinSegment seg;
      if (!sp.has("after_pose")) sp.fail_here("missing required key 'after_pose' (index of the pose the spin follows)");
      seg.after_pose = static_cast<std::size_t>(sp.integer("after_pose", 0, 0, n_poses - 1));
      const Vec3 ax = sp.vec3("axis", Vec3::UnitZ());
      if (ax.norm() < 1e-9) sp.fail("axis", "expected a non-zero axis");
      seg.axis_B = ax.normalized();
      if (!sp.has("rate_dps")) sp.fail_here("missing required key 'rate_dps'");
      seg.rate_radps = sp.number("rate_dps", 0.0, Range::any()) * units::kDegToRad;
      if (!sp.has("duration_s")) sp.fail_here("missing required key 'duration_s'");
      seg.duration_s = sp.number("duration_s", 0.0, Range::positive());
      seg.ramp_s = sp.number("ramp_s", 0.5, Range::positive());  // as sim::plan
      sp.finish();
      s.spins.push_back(seg);
    }
  } else {
    r.out()["spins"] = json::array();
  }
  r.finish();
  // the poses must expand (preset parameters, unit directions): fail here, at load time
  try {
    (void)sim::expand_poses(s, 1);
  } catch (const Error& e) {
    ctx.fail(has_preset ? "schedule.preset" : "schedule.poses", has_preset ? node["preset"] : node["poses"], e.what());
  }
}

void read_noise(const LoadContext& ctx, const YAML::Node& node, json& out, model::Stochastic& n, double sample_rate_hz) {
  MapReader r(ctx, node, "sensor.noise", out);
  n.noise_density_mps2_rthz = r.per_axis("noise_density_ug_rthz", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.bias_instability_mps2 = r.per_axis("bias_instability_ug", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.bias_instability_tau_s = r.per_axis("bias_instability_tau_s", 0.0, Range::nonneg());
  for (int i = 0; i < 3; ++i)
    if (n.bias_instability_mps2(i) > 0 && !(n.bias_instability_tau_s(i) > 0))
      r.fail(r.has("bias_instability_tau_s") ? "bias_instability_tau_s" : "bias_instability_ug",
             "bias_instability_ug[" + std::to_string(i) + "] > 0 needs bias_instability_tau_s[" + std::to_string(i) +
                 "] > 0 (the Gauss-Markov correlation time, s)");
  for (int i = 0; i < 3; ++i)
    if (n.bias_instability_tau_s(i) > 0 && n.bias_instability_tau_s(i) < 1.0 / sample_rate_hz)
      r.fail("bias_instability_tau_s", "correlation time " + fmt_num(n.bias_instability_tau_s(i)) + " s is shorter than a sample period (" +
                                           fmt_num(1.0 / sample_rate_hz) + " s)");
  n.random_walk_mps3_rthz = r.per_axis("random_walk_ug_per_s_rthz", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.turn_on_bias_sd_mps2 = r.per_axis("turn_on_bias_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  n.noise_orientation_coeff = r.per_axis("orientation_coeff", 0.0, Range::closed(-0.99, 100.0));
  n.noise_temperature_coeff_per_K = r.per_axis("temperature_coeff_per_c", 0.0, Range::any());
  n.spike_rate_hz = r.number("spike_rate_hz", 0.0, Range::nonneg());
  n.spike_size_mps2 = r.number("spike_size_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  if (n.spike_rate_hz > 0 && !(n.spike_size_mps2 > 0)) r.fail("spike_rate_hz", "spikes need spike_size_mg > 0");
  r.finish();
}

void read_temperature(const LoadContext& ctx, const YAML::Node& node, json& out, model::TemperatureProfile& t) {
  MapReader r(ctx, node, "sensor.temperature", out);
  const std::string prof = r.string("profile", "constant", {"constant", "ramp", "table"});
  t.start_c = r.number("start_c", 25.0, Range::closed(-273.15, 1000.0));
  r.declare({"ramp_c_per_s", "table"});
  if (prof == "constant") {
    t.kind = model::TemperatureProfile::Kind::constant;
    if (r.has("ramp_c_per_s")) r.fail("ramp_c_per_s", "ramp_c_per_s needs profile: ramp");
    if (r.has("table")) r.fail("table", "table needs profile: table");
  } else if (prof == "ramp") {
    t.kind = model::TemperatureProfile::Kind::ramp;
    if (!r.has("ramp_c_per_s")) r.fail("profile", "profile: ramp needs ramp_c_per_s");
    t.ramp_c_per_s = r.number("ramp_c_per_s", 0.0);
    if (r.has("table")) r.fail("table", "table needs profile: table");
  } else {
    t.kind = model::TemperatureProfile::Kind::table;
    if (r.has("ramp_c_per_s")) r.fail("ramp_c_per_s", "ramp_c_per_s needs profile: ramp");
    const YAML::Node tab = r.node("table");
    if (!tab.IsSequence() || tab.size() < 1) r.fail("profile", "profile: table needs table: [[t_s, temperature_c], ...]");
    json jt = json::array();
    for (std::size_t i = 0; i < tab.size(); ++i) {
      const std::string p = "sensor.temperature.table[" + std::to_string(i) + "]";
      const auto row = r.parse_list(p, tab[i], 2, Range::any(), "a pair [t_s, temperature_c]");
      if (!t.table_t_s.empty() && !(row[0] > t.table_t_s.back()))
        ctx.fail(p, tab[i], "table times must increase: " + fmt_num(row[0]) + " after " + fmt_num(t.table_t_s.back()));
      t.table_t_s.push_back(row[0]);
      t.table_c.push_back(row[1]);
      jt.push_back(row);
    }
    r.out()["table"] = jt;
  }
  r.finish();
}

/// Which convention the misalignment was given in (written into resolved and outputs).
void read_sensor(const LoadContext& ctx, const YAML::Node& node, json& out, model::SensorParams& sp, const sim::RigConfig& rig) {
  MapReader r(ctx, node, "sensor", out);
  auto& acq = sp.acq;
  auto& det = sp.det;
  acq.sample_rate_hz = r.number("sample_rate_hz", 100.0, Range::positive());
  {
    const double ratio = rig.physics_rate_hz / acq.sample_rate_hz;
    if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      r.fail("sample_rate_hz", "sample rate " + fmt_num(acq.sample_rate_hz) + " Hz must divide rig.physics_rate_hz (" +
                                   fmt_num(rig.physics_rate_hz) + " Hz) into a whole number of physics steps");
  }
  if (r.has("range_g")) acq.range_mps2 = r.number("range_g", kInf, Range::positive()) * g0;
  else r.out()["range_g"] = nullptr;
  if (r.has("resolution_mg") && r.has("resolution_ug")) r.fail("resolution_ug", "give the resolution once: resolution_mg or resolution_ug");
  if (r.has("resolution_ug")) acq.resolution_mps2 = r.number("resolution_ug", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  else acq.resolution_mps2 = r.number("resolution_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  {
    MapReader a(ctx, r.node("antialias"), "sensor.antialias", r.out()["antialias"]);
    acq.antialias_order = static_cast<int>(a.integer("order", 0, 0, 2));
    acq.antialias_bandwidth_hz = a.number("bandwidth_hz", 0.0, Range::nonneg());
    if (acq.antialias_order > 0 && !(acq.antialias_bandwidth_hz > 0)) a.fail("bandwidth_hz", "an anti-alias filter (order > 0) needs bandwidth_hz > 0");
    if (acq.antialias_order > 0 && acq.antialias_bandwidth_hz >= rig.physics_rate_hz / 2)
      a.fail("bandwidth_hz", "bandwidth " + fmt_num(acq.antialias_bandwidth_hz) + " Hz must be below half the physics rate (" +
                                 fmt_num(rig.physics_rate_hz / 2) + " Hz)");
    a.finish();
  }
  acq.timestamp_jitter_s = r.number("timestamp_jitter_us", 0.0, Range::nonneg()) * 1e-6;
  if (acq.timestamp_jitter_s >= 0.5 / acq.sample_rate_hz)
    r.fail("timestamp_jitter_us", "jitter must stay below half a sample period (" + fmt_num(0.5e6 / acq.sample_rate_hz) + " us)");
  acq.drop_probability = r.number("drop_probability", 0.0, Range::half_open(0.0, 0.5));

  det.K0_mps2 = r.per_axis("bias_mg", 0.0) * units::kMilliG_mps2;
  // Scale and misalignment: the angle form (scale_ppm + misalignment_deg), or one matrix form.
  const std::vector<std::string> forms = {"misalignment_deg", "M", "misalignment_matlab_pct", "imutk", "kalibr_M"};
  std::vector<std::string> given;
  for (const auto& f : forms)
    if (r.has(f)) given.push_back(f);
  const bool has_scale = r.has("scale_ppm");
  r.declare({"scale_ppm"});
  if (given.size() > 1)
    r.fail(given[1], "two misalignment forms at once (" + given[0] + " and " + given[1] + "): give exactly one of misalignment_deg "
                     "(with scale_ppm), M, misalignment_matlab_pct, imutk, kalibr_M");
  const std::string form = given.empty() ? "misalignment_deg" : given[0];
  if (form != "misalignment_deg" && has_scale)
    r.fail(form, form + " already holds the scale factors: give scale_ppm only with misalignment_deg");
  if (form == "M") {
    det.M_dev = r.mat3("M", Mat3::Identity()) - Mat3::Identity();
    r.out()["misalignment_form"] = "M: full matrix M_S = I + M_dev in sensor axes (rows = axes); M = M_S C_SB";
  } else if (form == "misalignment_matlab_pct") {
    det.M_dev = model::matrix_of_matlab_percent(r.mat3("misalignment_matlab_pct", 100.0 * Mat3::Identity())) - Mat3::Identity();
    r.out()["misalignment_form"] = "misalignment_matlab_pct: MATLAB accelparams AxesMisalignment, M_S = P/100";
  } else if (form == "kalibr_M") {
    const Mat3 Mk = r.mat3("kalibr_M", Mat3::Identity());
    if (Mk(0, 1) != 0 || Mk(0, 2) != 0 || Mk(1, 2) != 0)
      r.fail("kalibr_M", "Kalibr's scale-misalignment matrix is lower-triangular: entries above the diagonal must be 0");
    det.M_dev = Mk - Mat3::Identity();
    r.out()["misalignment_form"] = "kalibr_M: Kalibr lower-triangular M_k, M_S = M_k (C_i_b from mounting)";
  } else if (form == "imutk") {
    MapReader t(ctx, r.node("imutk"), "sensor.imutk", r.out()["imutk"]);
    model::ImuTkForm f;
    f.mis_yz = t.number("mis_yz", 0.0, Range::closed(-1.0, 1.0));
    f.mis_zy = t.number("mis_zy", 0.0, Range::closed(-1.0, 1.0));
    f.mis_zx = t.number("mis_zx", 0.0, Range::closed(-1.0, 1.0));
    f.scale = t.per_axis("scale", 1.0, Range::positive());
    t.finish();
    f.R_CB = Mat3::Identity();
    det.M_dev = model::matrix_of(f) - Mat3::Identity();
    r.out()["misalignment_form"] = "imutk: imu_tk T K (body case), M_S = (T K)^-1 (R_CB from mounting)";
  } else {
    const Vec3 scale = r.per_axis("scale_ppm", 0.0, Range::closed(-5e5, 5e5)) * 1e-6;
    Vec6 ang = Vec6::Zero();
    if (r.has("misalignment_deg")) {
      const auto l = r.list("misalignment_deg", 6, Range::closed(-45.0, 45.0), "a list of 6 angles [xy, xz, yx, yz, zx, zy] (deg)");
      for (int i = 0; i < 6; ++i) ang(i) = l[static_cast<std::size_t>(i)] * units::kDegToRad;
    }
    r.out()["misalignment_deg"] = std::vector<double>{ang(0) * units::kRadToDeg, ang(1) * units::kRadToDeg, ang(2) * units::kRadToDeg,
                                                      ang(3) * units::kRadToDeg, ang(4) * units::kRadToDeg, ang(5) * units::kRadToDeg};
    det.M_dev = M_dev_from_angles(scale, ang);
    r.out()["misalignment_form"] = "misalignment_deg: axis angles [xy, xz, yx, yz, zx, zy], tilt of axis i toward body axis j; gains 1 + scale_ppm";
  }
  det.dK1_asym = r.per_axis("asymmetry_ppm", 0.0) * 1e-6;
  det.K2_per_mps2 = r.per_axis("k2_ug_per_g2", 0.0) * (1e-6 / g0);
  det.K3_per_mps2sq = r.per_axis("k3_ug_per_g3", 0.0) * (1e-6 / (g0 * g0));
  det.Kip_per_mps2 = r.per_axis("kip_ug_per_g2", 0.0) * (1e-6 / g0);
  det.Kio_per_mps2 = r.per_axis("kio_ug_per_g2", 0.0) * (1e-6 / g0);
  det.TB_mps2_per_K = r.per_axis("tb_mg_per_c", 0.0) * units::kMilliG_mps2;
  det.TSF_per_K = r.per_axis("tsf_ppm_per_c", 0.0) * 1e-6;
  det.theta0_c = r.number("theta0_c", 25.0, Range::closed(-273.15, 1000.0));
  {
    const Mat3 se = r.mat3("size_effect_m", Mat3::Zero());
    for (int i = 0; i < 3; ++i) det.size_effect_r_B_m[static_cast<std::size_t>(i)] = se.row(i).transpose();
  }
  read_noise(ctx, r.node("noise"), r.out()["noise"], sp.noise, acq.sample_rate_hz);
  read_temperature(ctx, r.node("temperature"), r.out()["temperature"], sp.temperature);
  r.finish();
}

void read_calibration(const LoadContext& ctx, const YAML::Node& node, json& out, CalibrationConfig& c, const sim::ScheduleSpec& s) {
  MapReader r(ctx, node, "calibration", out);
  // external first, so methods may name them
  c.external.clear();
  if (r.has("external")) {
    const YAML::Node ext = r.node("external");
    if (!ext.IsSequence()) r.fail("external", "expected a list of {name, command}, got " + scalar_text(ext));
    json& je = r.out()["external"] = json::array();
    for (std::size_t i = 0; i < ext.size(); ++i) {
      je.push_back(json::object());
      MapReader e(ctx, ext[i], "calibration.external[" + std::to_string(i) + "]", je.back());
      if (!e.has("name")) e.fail_here("missing required key 'name'");
      if (!e.has("command")) e.fail_here("missing required key 'command' (with {readings} {schedule} {out} placeholders)");
      const std::string name = e.string("name", "");
      const std::string cmd = e.string("command", "");
      if (cmd.find("{out}") == std::string::npos) e.fail("command", "the command must contain the {out} placeholder (where it writes its result JSON)");
      if (cmd.find("{readings}") == std::string::npos) e.fail("command", "the command must contain the {readings} placeholder");
      for (const auto& [n, _] : c.external)
        if (n == name) e.fail("name", "duplicate external estimator name '" + name + "'");
      e.finish();
      c.external.emplace_back(name, cmd);
    }
  } else {
    r.out()["external"] = json::array();
  }
  c.external_timeout_s = r.number("external_timeout_s", 30.0, Range::positive());
  if (r.has("methods")) {
    const YAML::Node m = r.node("methods");
    std::vector<std::string> names;
    if (m.IsScalar()) names.push_back(m.Scalar());
    else if (m.IsSequence() && m.size() > 0) {
      for (std::size_t i = 0; i < m.size(); ++i) {
        if (!m[i].IsScalar()) ctx.fail("calibration.methods[" + std::to_string(i) + "]", m[i], "expected a method name, got " + scalar_text(m[i]));
        names.push_back(m[i].Scalar());
      }
    } else
      r.fail("methods", "expected a non-empty list of method names, got " + scalar_text(m));
    std::vector<std::string> valid = known_method_names();
    for (const auto& [n, _] : c.external) valid.push_back("external:" + n);
    valid.push_back("all");
    c.methods.clear();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& n = names[i];
      const YAML::Node ni = m.IsSequence() ? m[i] : m;
      if (std::find(valid.begin(), valid.end(), n) == valid.end()) {
        const std::string near = nearest_key(n, valid);
        std::string list;
        for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
        ctx.fail("calibration.methods" + (m.IsSequence() ? "[" + std::to_string(i) + "]" : std::string()), ni,
                 "unknown method '" + n + "': expected one of " + list + (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      if (std::find(c.methods.begin(), c.methods.end(), n) != c.methods.end())
        ctx.fail("calibration.methods", ni, "method '" + n + "' listed twice");
      c.methods.push_back(n);
    }
  }
  r.out()["methods"] = c.methods;
  {
    MapReader d(ctx, r.node("detector"), "calibration.detector", r.out()["detector"]);
    c.detector.window_s = d.number("window_s", 0.5, Range::positive());
    c.detector.min_interval_s = d.number("min_interval_s", 0.5, Range::positive());
    c.detector.trim_s = d.number("trim_s", 0.1, Range::nonneg());
    c.detector.threshold_factor = d.number("threshold_factor", 0.0, Range::nonneg());
    const double need = std::max(c.detector.window_s, c.detector.min_interval_s) + 2 * c.detector.trim_s;
    double dwell = s.dwell_s;
    std::string which = "schedule.dwell_s";
    for (std::size_t k = 0; k < s.poses.size(); ++k)
      if (s.poses[k].dwell_s && *s.poses[k].dwell_s < dwell) dwell = *s.poses[k].dwell_s, which = "schedule.poses[" + std::to_string(k) + "].dwell_s";
    if (dwell < need)
      d.fail(c.detector.window_s >= c.detector.min_interval_s ? "window_s" : "min_interval_s",
             which + " = " + fmt_num(dwell) + " s is shorter than the detector needs: max(window_s, min_interval_s) + 2 trim_s = " +
                 fmt_num(need) + " s (lengthen the dwell or shrink the detector)");
    d.finish();
  }
  r.finish();
}

// Drawable keys: how one scalar (SI) is written into SensorParams.
struct Drawable {
  std::string key;
  int dims;
  double to_si;  // file unit -> SI
  std::function<void(model::SensorParams&, int, double)> set;
};

const std::vector<Drawable>& drawables() {
  static const std::vector<Drawable> d = [] {
    std::vector<Drawable> v;
    auto add3 = [&](const std::string& key, double to_si, std::function<Vec3&(model::SensorParams&)> get) {
      v.push_back({key, 3, to_si, [get](model::SensorParams& p, int i, double x) { get(p)(i) = x; }});
    };
    add3("sensor.bias_mg", units::kMilliG_mps2, [](model::SensorParams& p) -> Vec3& { return p.det.K0_mps2; });
    v.push_back({"sensor.scale_ppm", 3, 1e-6, [](model::SensorParams& p, int i, double x) {
                   Vec3 s;
                   Vec6 a;
                   angles_from_M_dev(p.det.M_dev, s, a);
                   s(i) = x;
                   p.det.M_dev = M_dev_from_angles(s, a);
                 }});
    v.push_back({"sensor.misalignment_deg", 6, units::kDegToRad, [](model::SensorParams& p, int i, double x) {
                   Vec3 s;
                   Vec6 a;
                   angles_from_M_dev(p.det.M_dev, s, a);
                   a(i) = x;
                   p.det.M_dev = M_dev_from_angles(s, a);
                 }});
    add3("sensor.asymmetry_ppm", 1e-6, [](model::SensorParams& p) -> Vec3& { return p.det.dK1_asym; });
    add3("sensor.k2_ug_per_g2", 1e-6 / g0, [](model::SensorParams& p) -> Vec3& { return p.det.K2_per_mps2; });
    add3("sensor.k3_ug_per_g3", 1e-6 / (g0 * g0), [](model::SensorParams& p) -> Vec3& { return p.det.K3_per_mps2sq; });
    add3("sensor.kip_ug_per_g2", 1e-6 / g0, [](model::SensorParams& p) -> Vec3& { return p.det.Kip_per_mps2; });
    add3("sensor.kio_ug_per_g2", 1e-6 / g0, [](model::SensorParams& p) -> Vec3& { return p.det.Kio_per_mps2; });
    add3("sensor.tb_mg_per_c", units::kMilliG_mps2, [](model::SensorParams& p) -> Vec3& { return p.det.TB_mps2_per_K; });
    add3("sensor.tsf_ppm_per_c", 1e-6, [](model::SensorParams& p) -> Vec3& { return p.det.TSF_per_K; });
    add3("mounting.rotvec_deg", units::kDegToRad, [](model::SensorParams& p) -> Vec3& { return p.det.C_SB_rotvec_rad; });
    add3("sensor.noise.noise_density_ug_rthz", units::kMicroG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.noise.noise_density_mps2_rthz; });
    add3("sensor.noise.random_walk_ug_per_s_rthz", units::kMicroG_mps2,
         [](model::SensorParams& p) -> Vec3& { return p.noise.random_walk_mps3_rthz; });
    add3("sensor.noise.turn_on_bias_mg", units::kMilliG_mps2, [](model::SensorParams& p) -> Vec3& { return p.noise.turn_on_bias_sd_mps2; });
    return v;
  }();
  return d;
}

void read_montecarlo(const LoadContext& ctx, const YAML::Node& node, json& out, MonteCarloConfig& mc) {
  MapReader r(ctx, node, "montecarlo", out);
  mc.trials = static_cast<int>(r.integer("trials", 200, 1, 100'000'000));
  mc.draws.clear();
  json& jd = r.out()["draw"] = json::object();
  if (r.has("draw")) {
    const YAML::Node d = r.node("draw");
    if (!d.IsMap()) r.fail("draw", "expected a map of key -> distribution, got " + scalar_text(d));
    static const std::regex re("^([A-Za-z_][A-Za-z0-9_.]*)(\\[([0-9]+)\\])?$");
    std::vector<std::string> keys;
    for (const auto& dr : drawables()) keys.push_back(dr.key);
    for (const auto& kv : d) {
      const std::string k = kv.first.as<std::string>();
      const std::string path = "montecarlo.draw." + k;
      std::smatch m;
      if (!std::regex_match(k, m, re)) ctx.fail(path, kv.first, "expected a scenario key like sensor.bias_mg or sensor.bias_mg[1]");
      const std::string base = m[1].str();
      const Drawable* dr = nullptr;
      for (const auto& x : drawables())
        if (x.key == base) dr = &x;
      if (!dr) {
        const std::string near = nearest_key(base, keys);
        std::string list;
        for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
        ctx.fail(path, kv.first, "key '" + base + "' cannot be drawn per trial: expected one of " + list +
                                     (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      int axis_lo = 0, axis_hi = dr->dims;
      if (m[3].matched) {
        const int a = std::stoi(m[3].str());
        if (a >= dr->dims) ctx.fail(path, kv.first, "index " + std::to_string(a) + " out of range: " + base + " has " + std::to_string(dr->dims) + " values");
        axis_lo = a, axis_hi = a + 1;
      }
      MapReader spec(ctx, kv.second, path, jd[k]);
      if (!kv.second.IsMap()) spec.fail_here("expected {dist: fixed|normal|uniform, ...}");
      const std::string dist = spec.string("dist", "", {"fixed", "normal", "uniform"});
      if (dist.empty()) spec.fail_here("missing required key 'dist' (fixed, normal or uniform)");
      spec.declare({"value", "mean", "sd", "low", "high"});
      auto per = [&](const std::string& key, const Range& rg) -> std::vector<double> {
        if (!spec.has(key)) spec.fail_here("dist: " + dist + " needs '" + key + "'");
        const YAML::Node n = kv.second[key];
        std::vector<double> v;
        const int n_ax = axis_hi - axis_lo;
        if (n.IsScalar()) v.assign(static_cast<std::size_t>(n_ax), parse_number(ctx, path + "." + key, n, rg));
        else v = spec.parse_list(path + "." + key, n, static_cast<std::size_t>(n_ax), rg,
                                 n_ax == 1 ? "a number" : "a number or one value per axis");
        spec.out()[key] = v;
        return v;
      };
      std::vector<double> a, b;
      ParamDraw::Kind kind = ParamDraw::Kind::fixed;
      if (dist == "fixed") {
        a = per("value", Range::any());
        b.assign(a.size(), 0.0);
        for (const char* bad : {"mean", "sd", "low", "high"})
          if (spec.has(bad)) spec.fail(bad, std::string("'") + bad + "' does not go with dist: fixed (use value)");
      } else if (dist == "normal") {
        kind = ParamDraw::Kind::normal;
        a = per("mean", Range::any());
        b = per("sd", Range::nonneg());
        for (const char* bad : {"value", "low", "high"})
          if (spec.has(bad)) spec.fail(bad, std::string("'") + bad + "' does not go with dist: normal (use mean, sd)");
      } else {
        kind = ParamDraw::Kind::uniform;
        a = per("low", Range::any());
        b = per("high", Range::any());
        for (std::size_t i = 0; i < a.size(); ++i)
          if (!(b[i] >= a[i])) spec.fail("high", "high (" + fmt_num(b[i]) + ") must be >= low (" + fmt_num(a[i]) + ")");
        for (const char* bad : {"value", "mean", "sd"})
          if (spec.has(bad)) spec.fail(bad, std::string("'") + bad + "' does not go with dist: uniform (use low, high)");
      }
      spec.finish();
      for (int ax = axis_lo; ax < axis_hi; ++ax) {
        ParamDraw pd;
        pd.key = base + "[" + std::to_string(ax) + "]";
        for (const auto& existing : mc.draws)
          if (existing.key == pd.key) ctx.fail(path, kv.first, "parameter " + pd.key + " is drawn twice");
        pd.kind = kind;
        const std::size_t j = static_cast<std::size_t>(ax - axis_lo);
        pd.a = a[j] * dr->to_si;
        pd.b = b[j] * dr->to_si;
        const auto set = dr->set;
        pd.apply = [set, ax](model::SensorParams& p, double v) { set(p, ax, v); };
        mc.draws.push_back(std::move(pd));
      }
    }
  }
  r.finish();
}

// ---------------------------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------------------------

void apply_override(YAML::Node root, const SetOverride& o) {
  YAML::Node value;
  try {
    value = YAML::Load(o.value_text);
  } catch (const YAML::Exception& e) {
    throw Error("--set '" + o.expression + "': the value is not valid YAML: " + e.msg);
  }
  if (!value.IsDefined() || value.IsNull()) throw Error("--set '" + o.expression + "': missing value after '='");
  YAML::Node cur = root;
  std::vector<KeyPathElement> done;
  for (std::size_t i = 0; i < o.elements.size(); ++i) {
    const auto& e = o.elements[i];
    const bool last = i + 1 == o.elements.size();
    const std::string here = key_path_string(done);
    if (!e.is_index()) {
      if (!(cur.IsMap() || cur.IsNull() || !cur.IsDefined()))
        throw Error("--set '" + o.expression + "': '" + here + "' is " + scalar_text(cur) + ", not a map, so it has no key '" + e.key + "'");
      if (last) {
        cur[e.key] = value;
      } else {
        YAML::Node next = cur[e.key];
        if (!next.IsDefined() || next.IsNull()) {
          cur[e.key] = YAML::Node(o.elements[i + 1].is_index() ? YAML::NodeType::Sequence : YAML::NodeType::Map);
          next = cur[e.key];
        }
        cur.reset(next);
      }
    } else {
      const auto numeric = [](const std::string& t) {
        char* end = nullptr;
        std::strtod(t.c_str(), &end);
        return !t.empty() && end == t.c_str() + t.size();
      };
      if (cur.IsScalar() && e.index < 3 && numeric(cur.Scalar())) {
        // a per-axis scalar is widened to [v, v, v] so one axis can be set
        const std::string s = cur.Scalar();
        YAML::Node seq(YAML::NodeType::Sequence);
        for (int k = 0; k < 3; ++k) seq.push_back(s);
        cur = seq;  // assigns in place (cur refers to the map entry)
      }
      if (!cur.IsSequence()) throw Error("--set '" + o.expression + "': '" + here + "' is " + scalar_text(cur) + ", not a list");
      if (e.index >= cur.size())
        throw Error("--set '" + o.expression + "': index " + std::to_string(e.index) + " out of range, '" + here + "' has " +
                    std::to_string(cur.size()) + " elements");
      if (last) {
        cur[e.index] = value;
      } else {
        YAML::Node next = cur[e.index];
        cur.reset(next);
      }
    }
    done.push_back(e);
  }
}

Scenario load_from_node(YAML::Node root, const std::string& source, const std::vector<std::string>& set_overrides) {
  LoadContext ctx;
  ctx.file = source;
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw Error(source + ": expected a scenario (a map of keys at the top level), got " + scalar_text(root));
  for (const auto& expr : set_overrides) {
    const SetOverride o = parse_set_override(expr);
    apply_override(root, o);
    ctx.overrides[o.path] = o.expression;
  }

  Scenario sc;
  sc.source_file = source;
  json out = json::object();
  MapReader top(ctx, root, "", out);
  if (!top.has("name")) throw Error(source + ": missing required key 'name' (a short identifier of the scenario)");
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

Scenario load_scenario_text(const std::string& yaml_text, const std::string& source_name, const std::vector<std::string>& set_overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ", col " + std::to_string(e.mark.column + 1) +
                "): " + e.msg);
  }
  try {
    return load_from_node(root, source_name, set_overrides);
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ": (line " + std::to_string(e.mark.line + 1) + ", col " + std::to_string(e.mark.column + 1) + "): " + e.msg);
  }
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read scenario file '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_scenario_text(ss.str(), path, set_overrides);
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
