#pragma once
// What both rigs need of Bullet: Eigen ↔ btVector3 and a collision configuration sized for a
// rig (at most two colliders, no contacts; Bullet's default pools cost megabytes per world).
#include <btBulletDynamicsCommon.h>

#include "rigs.hpp"

namespace accelbench::sim::detail {

inline btDefaultCollisionConstructionInfo pool_info() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = kCollisionPoolSize;
  info.m_defaultMaxCollisionAlgorithmPoolSize = kCollisionPoolSize;
  return info;
}

inline btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

}  // namespace accelbench::sim::detail
