// The error of the temporal cache's E(t+1) estimate (the paper's Table 1 and
// Fig. 7): every record created in a run of `trc` (extrapolated gradients),
// its E(t+1) estimated by reprojection and by the constant guess E(t), each
// against a fresh gather at t+1 on the same samples and estimator.
#pragma once

#include <vector>

#include "renderer/render/session.h"

namespace trc {

struct EstimateErrors {
  // Per record: |luminance error| relative to the true E(t+1), floored at 5 %
  // of the median (dark records would otherwise give meaningless ratios).
  std::vector<double> reprojection, constant;
  double estimate_seconds = 0;  // the reprojections, one thread
  double gather_seconds = 0;    // a fresh record's hemisphere for each (the truth), one thread
  double record_seconds = 0;    // placing, gathering and estimating records (all threads, wall)
  int estimated = 0, created = 0;
};

// Frames [first, first + count) of `settings`' job on `session` (its accel is
// moved between frames and left at the last one).
EstimateErrors estimate_errors(const Settings& settings, Session& session, int first, int count);

struct ErrorSummary {
  double min = 0, max = 0, mean = 0, median = 0;
};
ErrorSummary summarize(std::vector<double> v);

}  // namespace trc
