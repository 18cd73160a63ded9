#pragma once
// Numbers in messages and notes. model/ is below every library that writes them and links no
// formatting library, so this is the standard library's:
//
//   num(x, d)  x as an ostream prints it at precision d: the shorter of fixed and scientific
//              with d significant digits, trailing zeros dropped (printf "%.{d}g"):
//              num(0.5, 6) = "0.5", num(1e6, 6) = "1e+06", num(1.0 / 3, 4) = "0.3333"
//   vec(v, d)  "(v0, v1, …)", each coefficient as num(·, d)
#include <Eigen/Core>
#include <sstream>
#include <string>

namespace accelbench::model {

/// x with significant_digits significant digits; 6 is an ostream's default precision.
inline std::string num(double x, int significant_digits = 6) {
  std::ostringstream os;
  os.precision(significant_digits);
  os << x;
  return os.str();
}

/// "(v0, v1, …)" with each coefficient as num(·, significant_digits).
template <typename Derived>
std::string vec(const Eigen::MatrixBase<Derived>& v, int significant_digits = 6) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i), significant_digits);
  return s + ")";
}

}  // namespace accelbench::model
