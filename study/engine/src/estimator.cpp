#include "accelbench/study/engine/estimator.hpp"

namespace accelbench::study {

calib::CalibInput make_calib_input(const TrialContext& ctx, bool known_poses) {
  calib::CalibInput in;
  in.intervals = ctx.intervals;
  in.gravity_mps2 = ctx.gravity_mps2;
  in.pose_sd_rad = ctx.pose_sd_rad;
  in.diagnostics = false;  // a trial needs the estimate alone; the checks cost as much as the fit
  in.poses = known_poses ? calib::observations(ctx.intervals, ctx.association, ctx.windows)
                         : calib::observations(ctx.intervals);
  return in;
}

calib::Estimate Estimator::run_trial(const TrialContext& ctx) const {
  return estimate(make_calib_input(ctx, known_poses()));
}

}  // namespace accelbench::study
