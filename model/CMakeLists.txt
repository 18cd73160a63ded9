# model/: sensor vocabulary and the defect model. Eigen only (threads for the Allan deviation of
# long records).
accelbench_library(model PUBLIC_DEPS Eigen3::Eigen PRIVATE_DEPS Threads::Threads)
