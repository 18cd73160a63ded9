// Seeded test data: three standard normal draws as one vector, in a fixed order.
#pragma once

#include <Eigen/Core>

#include "accelbench/model/rng.hpp"

namespace accelbench::test {

/// (x, y, z) drawn z first, then y, then x. `Vec3(rng.normal(), rng.normal(), rng.normal())`
/// leaves the order to the compiler (a call's arguments are unsequenced): GCC draws right to
/// left, clang left to right, so the same seed gave each compiler other data. This is GCC's
/// order, the one the seeded test data were made with.
inline Eigen::Vector3d normal_vec3(model::RandomStream& rng) {
  const double z = rng.normal();
  const double y = rng.normal();
  const double x = rng.normal();
  return {x, y, z};
}

}  // namespace accelbench::test
