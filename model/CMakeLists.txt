# model/: sensor vocabulary and the defect model. Eigen only (plus header-only RNG; threads for
# the Allan deviation of long records).
accelbench_library(model PUBLIC_DEPS Eigen3::Eigen PRIVATE_DEPS accelbench_rng Threads::Threads)
