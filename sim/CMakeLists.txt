# sim/: Bullet rigs and pose schedules. Bullet stays private: no Bullet type in sim's headers.
accelbench_library(sim PUBLIC_DEPS accelbench::model Eigen3::Eigen PRIVATE_DEPS accelbench_bullet)
