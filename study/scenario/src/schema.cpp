#include "schema.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include "accelbench/study/sys/text.hpp"

namespace accelbench::study::schema {

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::text() const {
  // Bounds are short literals: an ostream's default 6 digits.
  const auto num = [](double v) { return model::num(v); };
  if (lo == -kInf && hi == kInf) return "a finite number";
  if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + num(lo);
  if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + num(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
}

std::string LoadContext::where(const std::string& path, const YAML::Node& node) const {
  for (const auto& [p, expr] : overrides) {
    if (path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                      (path[p.size()] == '.' || path[p.size()] == '[')))
      return "(from --set '" + expr + "')";
  }
  if (node.IsDefined() && !node.Mark().is_null())
    return "(line " + std::to_string(node.Mark().line + 1) + ", col " +
           std::to_string(node.Mark().column + 1) + ")";
  return "";
}

void LoadContext::fail(const std::string& path, const YAML::Node& node, const std::string& what) const {
  std::string w = where(path, node);
  throw Error(file + ": " + path + (w.empty() ? "" : " " + w) + ": " + what);
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  if (n.IsNull()) return "nothing (null)";
  return "an undefined value";
}

std::string join_path(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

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
    if (s == ".inf" || s == ".Inf" || s == "+.inf")
      v = kInf, ok = true;
    else if (s == "-.inf" || s == "-.Inf")
      v = -kInf, ok = true;
  }
  if (!ok) ctx.fail(path, n, "expected a number, got " + scalar_text(n));
  if (!std::isfinite(v) && !(r.hi == kInf && v == kInf))
    ctx.fail(path, n, "expected a finite number, got " + scalar_text(n));
  if (!r.contains(v)) ctx.fail(path, n, "value " + fmt_num(v) + " out of range: expected " + r.text());
  return v;
}

MapReader::MapReader(const LoadContext& ctx, const YAML::Node& node, std::string path, json& out)
    : ctx_(ctx), node_(node), path_(std::move(path)), out_(out) {
  if (!out_.is_object()) out_ = json::object();
  if (!node_.IsDefined() || node_.IsNull()) return;
  if (!node_.IsMap())
    ctx_.fail(path_.empty() ? "(top level)" : path_, node_,
              "expected a map of keys, got " + scalar_text(node_));
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!seen.insert(k).second) ctx_.fail(join_path(path_, k), kv.first, "duplicate key '" + k + "'");
  }
}

void MapReader::declare(std::initializer_list<const char*> keys) {
  for (const char* k : keys) known_.emplace_back(k);
}

bool MapReader::has(const std::string& key) {
  known_.push_back(key);
  if (!node_.IsMap()) return false;
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

YAML::Node MapReader::node(const std::string& key) {
  known_.push_back(key);
  if (!node_.IsMap()) return YAML::Node();
  return node_[key];
}

double MapReader::number(const std::string& key, double def, const Range& r) {
  double v = def;
  if (has(key)) v = parse_number(ctx_, sub(key), node_[key], r);
  out_[key] = v;
  return v;
}

std::optional<double> MapReader::opt_number(const std::string& key, const Range& r) {
  if (!has(key)) return std::nullopt;
  const double v = parse_number(ctx_, sub(key), node_[key], r);
  out_[key] = v;
  return v;
}

long long MapReader::integer(const std::string& key, long long def, long long lo, long long hi) {
  long long v = def;
  if (has(key)) {
    const YAML::Node n = node_[key];
    const double d = parse_number(ctx_, sub(key), n, Range::any());
    if (d != std::floor(d) || std::abs(d) > 9e15)
      ctx_.fail(sub(key), n, "expected an integer, got " + scalar_text(n));
    v = static_cast<long long>(d);
    if (v < lo || v > hi)
      ctx_.fail(sub(key), n,
                "value " + std::to_string(v) + " out of range: expected an integer in [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  out_[key] = v;
  return v;
}

std::uint64_t MapReader::uint64(const std::string& key, std::uint64_t def) {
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

bool MapReader::boolean(const std::string& key, bool def) {
  bool v = def;
  if (has(key)) {
    const YAML::Node n = node_[key];
    const std::string s = n.IsScalar() ? n.Scalar() : std::string();
    if (s == "true" || s == "True" || s == "yes" || s == "on")
      v = true;
    else if (s == "false" || s == "False" || s == "no" || s == "off")
      v = false;
    else
      ctx_.fail(sub(key), n, "expected true or false, got " + scalar_text(n));
  }
  out_[key] = v;
  return v;
}

std::string MapReader::string(const std::string& key, const std::string& def,
                              const std::vector<std::string>& allowed) {
  std::string v = def;
  if (has(key)) {
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) ctx_.fail(sub(key), n, "expected a string, got " + scalar_text(n));
    v = n.Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      const std::string near = nearest_key(v, allowed);
      ctx_.fail(sub(key), n,
                "unknown value '" + v + "': expected one of " + list +
                    (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  }
  out_[key] = v;
  return v;
}

std::vector<double> MapReader::list(const std::string& key, std::size_t n_expected, const Range& r,
                                    const char* what) {
  const YAML::Node n = node_[key];
  return parse_list(sub(key), n, n_expected, r, what);
}

std::vector<double> MapReader::parse_list(const std::string& path, const YAML::Node& n,
                                          std::size_t n_expected, const Range& r, const char* what) const {
  if (!n.IsSequence() || (n_expected > 0 && n.size() != n_expected))
    ctx_.fail(path, n, std::string("expected ") + what + ", got " + scalar_text(n));
  std::vector<double> v;
  for (std::size_t i = 0; i < n.size(); ++i)
    v.push_back(parse_number(ctx_, path + "[" + std::to_string(i) + "]", n[i], r));
  return v;
}

Vec3 MapReader::vec3(const std::string& key, const Vec3& def, const Range& r) {
  Vec3 v = def;
  if (has(key)) {
    const auto l = list(key, 3, r, "a list of 3 numbers [x, y, z]");
    v = Vec3(l[0], l[1], l[2]);
  }
  out_[key] = {v(0), v(1), v(2)};
  return v;
}

Vec3 MapReader::per_axis(const std::string& key, double def, const Range& r) {
  Vec3 v = Vec3::Constant(def);
  if (has(key)) {
    const YAML::Node n = node_[key];
    if (n.IsScalar())
      v = Vec3::Constant(parse_number(ctx_, sub(key), n, r));
    else if (n.IsSequence() && n.size() == 3) {
      const auto l = list(key, 3, r, "");
      v = Vec3(l[0], l[1], l[2]);
    } else
      ctx_.fail(sub(key), n, "expected a number or a list of 3 numbers [x, y, z], got " + scalar_text(n));
  }
  out_[key] = {v(0), v(1), v(2)};
  return v;
}

Mat3 MapReader::mat3(const std::string& key, const Mat3& def) {
  Mat3 M = def;
  if (has(key)) {
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() != 3)
      ctx_.fail(sub(key), n, "expected a 3x3 matrix [[..], [..], [..]], got " + scalar_text(n));
    for (std::size_t r = 0; r < 3; ++r) {
      const auto row =
          parse_list(sub(key) + "[" + std::to_string(r) + "]", n[r], 3, Range::any(), "a row of 3 numbers");
      for (int c = 0; c < 3; ++c) M(static_cast<int>(r), c) = row[static_cast<std::size_t>(c)];
    }
  }
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({M(r, 0), M(r, 1), M(r, 2)});
  out_[key] = j;
  return M;
}

void MapReader::fail(const std::string& key, const std::string& what) const {
  ctx_.fail(sub(key), node_.IsMap() ? node_[key] : node_, what);
}

void MapReader::fail_here(const std::string& what) const {
  ctx_.fail(path_.empty() ? "(top level)" : path_, node_, what);
}

void MapReader::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    const std::string near = nearest_key(k, known_);
    std::string w = ctx_.where(join_path(path_, k), kv.first);
    throw Error(ctx_.file + ": unknown key '" + k + "' at " + (path_.empty() ? "top level" : path_) +
                (w.empty() ? "" : " " + w) + (near.empty() ? "" : "; did you mean '" + near + "'?"));
  }
}

}  // namespace accelbench::study::schema
