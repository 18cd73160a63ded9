#pragma once
// The schema reader under every section of the loader: a walk over the YAML tree in which each
// map is read through a MapReader that records every key it asks for. So
//   - a key present but never asked for is an error naming the nearest known key, and
//   - every value read is written to `out` in the file's units, defaults included, which makes
//     the resolved JSON the complete scenario.
// Numbers are checked against a Range; messages name the file, key path and where the value
// came from (line and column, or the --set expression).
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/text.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::study::schema {

using nlohmann::json;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A number quoted back in a message: 12 significant digits, enough to tell a rejected value
/// from the bound it broke.
inline std::string fmt_num(double v) { return model::num(v, 12); }

/// The values a number may take: lo..hi, each end open or closed (infinite ends: unbounded).
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, kInf, true, false}; }
  static Range nonneg() { return {0.0, kInf, false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }
  bool contains(double v) const;
  /// For messages: "a finite number", "> 0", "in [10, 1e+06]".
  std::string text() const;
};

/// Shared state of one load: file name and which paths came from --set.
struct LoadContext {
  std::string file;
  std::map<std::string, std::string> overrides;  // path -> expression

  /// Where a node is, for messages: "(line L, col C)" or "(from --set 'expr')".
  std::string where(const std::string& path, const YAML::Node& node) const;
  [[noreturn]] void fail(const std::string& path, const YAML::Node& node, const std::string& what) const;
};

/// What a node holds, for messages: "'text'", "a list of 3", "a map", "nothing (null)".
std::string scalar_text(const YAML::Node& n);

/// "base.key", or "key" at the top level.
std::string join_path(const std::string& base, const std::string& key);

/// A number in r from a scalar (a numeric spelling or YAML's .inf); throws naming path.
double parse_number(const LoadContext& ctx, const std::string& path, const YAML::Node& n, const Range& r);

/// One map of the scenario: typed reads with defaults, each written to out.
class MapReader {
 public:
  MapReader(const LoadContext& ctx, const YAML::Node& node, std::string path, json& out);

  const std::string& path() const { return path_; }
  std::string sub(const std::string& key) const { return join_path(path_, key); }
  json& out() { return out_; }

  /// Declares keys read conditionally, so they are never reported as unknown.
  void declare(std::initializer_list<const char*> keys);

  bool has(const std::string& key);
  YAML::Node node(const std::string& key);

  double number(const std::string& key, double def, const Range& r = Range::any());
  std::optional<double> opt_number(const std::string& key, const Range& r = Range::any());
  long long integer(const std::string& key, long long def, long long lo, long long hi);
  std::uint64_t uint64(const std::string& key, std::uint64_t def);
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed = {});
  /// Fixed-length list of numbers.
  std::vector<double> list(const std::string& key, std::size_t n_expected, const Range& r, const char* what);
  std::vector<double> parse_list(const std::string& path, const YAML::Node& n, std::size_t n_expected,
                                 const Range& r, const char* what) const;
  /// A geometric 3-vector: a list of exactly 3 numbers.
  Vec3 vec3(const std::string& key, const Vec3& def, const Range& r = Range::any());
  /// A per-axis value: a scalar (same for x, y, z) or a list of 3.
  Vec3 per_axis(const std::string& key, double def, const Range& r = Range::any());
  Mat3 mat3(const std::string& key, const Mat3& def);

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void fail_here(const std::string& what) const;

  /// Every key present must have been asked for.
  void finish() const;

 private:
  const LoadContext& ctx_;
  YAML::Node node_;
  std::string path_;
  json& out_;
  std::vector<std::string> known_;
};

}  // namespace accelbench::study::schema
