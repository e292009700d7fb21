// Association of estimated and ground-truth poses by timestamp.
#pragma once

#include <vector>

namespace dymslam {

struct TimeMatch {
  int est = 0;  // index into the estimate
  int gt = 0;   // index into the ground truth
};

// Default tolerance: half the median ground-truth period, or 1 ms when the
// ground truth has fewer than two timestamps.
double defaultTimeTolerance(const std::vector<double>& gt_times);

// For every estimate the nearest ground-truth time within `tolerance` (s);
// each ground-truth index is used at most once (the closest estimate wins).
// Result sorted by ground-truth time.
std::vector<TimeMatch> associateByTime(const std::vector<double>& est_times,
                                       const std::vector<double>& gt_times, double tolerance);

}  // namespace dymslam
