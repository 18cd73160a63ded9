#pragma once
// sim's messages quote numbers to 10 significant digits, formatted by model/text.hpp.
#include <Eigen/Core>
#include <string>

#include "accelbench/model/text.hpp"

namespace accelbench::sim::detail {

inline constexpr int kMessageDigits = 10;

inline std::string num(double x) { return model::num(x, kMessageDigits); }

template <typename Derived>
std::string str(const Eigen::MatrixBase<Derived>& v) {
  return model::vec(v, kMessageDigits);
}

}  // namespace accelbench::sim::detail
