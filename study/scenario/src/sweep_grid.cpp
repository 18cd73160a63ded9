#include "accelbench/study/scenario/sweep_grid.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <set>

#include "accelbench/model/types.hpp"

namespace accelbench::study {

std::vector<double> VaryAxis::values() const {
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(steps));
  if (steps == 1) {
    v.push_back(start);
    return v;
  }
  for (int j = 0; j < steps; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(steps - 1);
    if (j == 0 || j == steps - 1)
      v.push_back(j == 0 ? start : stop);  // exact end points, no rounding drift
    else if (log)
      // the ratio can overflow or underflow for extreme ends (1e-308:1e308): then in logs
      v.push_back(std::isnormal(stop / start)
                      ? start * std::pow(stop / start, u)
                      : std::exp(std::log(start) + u * (std::log(stop) - std::log(start))));
    else
      // stop − start can overflow (-1e308:1e308): then as a weighted mean of the ends
      v.push_back(std::isfinite(stop - start) ? start + u * (stop - start) : (1.0 - u) * start + u * stop);
  }
  return v;
}

namespace {

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && std::isfinite(out);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t pos = 0;
  while (true) {
    const auto q = s.find(sep, pos);
    parts.push_back(s.substr(pos, q == std::string::npos ? std::string::npos : q - pos));
    if (q == std::string::npos) break;
    pos = q + 1;
  }
  return parts;
}

bool valid_key(const std::string& k) {
  if (k.empty() || k.size() > 256) return false;
  for (unsigned char c : k)
    if (!(std::isalnum(c) || c == '_' || c == '.' || c == '[' || c == ']' || c == '-')) return false;
  return k.front() != '.' && k.back() != '.';
}

}  // namespace

VaryAxis parse_vary(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return Error("--vary '" + text + "': " + why + " (expected key=START:STOP:STEPS[:log|:lin])");
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  VaryAxis a;
  a.key = text.substr(0, eq);
  if (!valid_key(a.key)) throw bad("key '" + a.key + "' is not a scenario key path");
  const auto parts = split(text.substr(eq + 1), ':');
  if (parts.size() < 3 || parts.size() > 4)
    throw bad("need 3 or 4 ':'-separated fields, got " + std::to_string(parts.size()));
  if (!parse_double(parts[0], a.start)) throw bad("START '" + parts[0] + "' is not a finite number");
  if (!parse_double(parts[1], a.stop)) throw bad("STOP '" + parts[1] + "' is not a finite number");
  const std::string& st = parts[2];
  bool digits = !st.empty() && st.size() <= 6;
  for (char c : st) digits = digits && c >= '0' && c <= '9';
  if (!digits) throw bad("STEPS '" + st + "' is not a positive integer");
  a.steps = std::stoi(st);
  if (a.steps < 1 || a.steps > 10000) throw bad("STEPS " + st + " out of range 1..10000");
  if (parts.size() == 4) {
    if (parts[3] == "log")
      a.log = true;
    else if (parts[3] != "lin")
      throw bad("scale '" + parts[3] + "' is neither 'log' nor 'lin'");
  }
  if (a.log && !(a.start > 0.0 && a.stop > 0.0)) throw bad("a log axis needs START > 0 and STOP > 0");
  if (a.steps == 1 && a.start != a.stop) throw bad("STEPS 1 needs START == STOP");
  if (a.steps > 1 && a.start == a.stop) throw bad("START == STOP with STEPS > 1 repeats one point");
  for (double v : a.values())
    if (!std::isfinite(v)) throw bad("a grid value is not finite (START/STOP too extreme)");
  return a;
}

std::vector<std::string> GridPoint::overrides(const std::vector<VaryAxis>& axes) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < axes.size() && i < values.size(); ++i)
    out.push_back(fmt::format("{}={}", axes[i].key, values[i]));
  return out;
}

std::vector<GridPoint> make_grid(const std::vector<VaryAxis>& axes) {
  if (axes.empty()) throw Error("sweep: no --vary axis given");
  std::set<std::string> keys;
  std::size_t total = 1;
  for (const auto& a : axes) {
    if (!keys.insert(a.key).second) throw Error("sweep: --vary key '" + a.key + "' given twice");
    total *= static_cast<std::size_t>(a.steps);
    if (total > 100000) throw Error("sweep: grid has more than 100000 points");
  }
  std::vector<std::vector<double>> vals;
  for (const auto& a : axes) vals.push_back(a.values());
  std::vector<GridPoint> grid;
  grid.reserve(total);
  std::vector<std::size_t> idx(axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    GridPoint p;
    for (std::size_t i = 0; i < axes.size(); ++i) p.values.push_back(vals[i][idx[i]]);
    grid.push_back(std::move(p));
    for (std::size_t i = axes.size(); i-- > 0;) {
      if (++idx[i] < vals[i].size()) break;
      idx[i] = 0;
    }
  }
  return grid;
}

}  // namespace accelbench::study
