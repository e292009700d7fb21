// KITTI odometry devkit style relative errors over 100..800 m sub-sequences.
#include <cmath>

#include "dymslam/eval/camera_metrics.h"

namespace dymslam {

KittiRelativeError kittiRelativeError(const std::vector<SE3>& gt, const std::vector<SE3>& est, int step) {
  static const double kLengths[] = {100, 200, 300, 400, 500, 600, 700, 800};
  KittiRelativeError r;
  if (gt.size() < 2 || step < 1) return r;
  std::vector<double> dist(gt.size(), 0.0);
  for (size_t i = 1; i < gt.size(); ++i)
    dist[i] = dist[i - 1] + (gt[i].translation() - gt[i - 1].translation()).norm();
  double sum_t = 0, sum_r = 0;
  int n = 0;
  for (size_t first = 0; first < gt.size(); first += step) {
    for (double len : kLengths) {
      size_t last = first;
      while (last < gt.size() && dist[last] <= dist[first] + len) ++last;
      if (last >= gt.size()) continue;
      const SE3 dg = gt[first].inverse() * gt[last];
      const SE3 de = est[first].inverse() * est[last];
      const SE3 E = dg.inverse() * de;
      sum_t += E.translation().norm() / len;
      sum_r += rotationAngle(E.linear()) / len;
      ++n;
    }
  }
  r.segments = n;
  if (n > 0) {
    r.t_rel_percent = 100.0 * sum_t / n;
    r.r_rel_deg_per_100m = 100.0 * (180.0 / M_PI) * sum_r / n;
  }
  return r;
}

}  // namespace dymslam
