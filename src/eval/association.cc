#include "dymslam/eval/association.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dymslam {

double defaultTimeTolerance(const std::vector<double>& gt_times) {
  if (gt_times.size() < 2) return 1e-3;
  std::vector<double> t = gt_times;
  std::sort(t.begin(), t.end());
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double period = d[d.size() / 2];
  return period > 0 ? 0.5 * period : 1e-3;
}

std::vector<TimeMatch> associateByTime(const std::vector<double>& est_times,
                                       const std::vector<double>& gt_times, double tolerance) {
  std::vector<int> order(gt_times.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return gt_times[a] < gt_times[b]; });
  std::vector<double> sorted(order.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = gt_times[order[i]];

  // best[g] = (|dt|, est index) of the closest estimate for ground truth g.
  std::vector<std::pair<double, int>> best(gt_times.size(), {INFINITY, -1});
  for (size_t e = 0; e < est_times.size(); ++e) {
    const double t = est_times[e];
    auto it = std::lower_bound(sorted.begin(), sorted.end(), t);
    int cand = -1;
    double dt = INFINITY;
    for (auto j : {it - sorted.begin() - 1, it - sorted.begin()}) {
      if (j < 0 || j >= static_cast<long>(sorted.size())) continue;
      const double d = std::abs(sorted[j] - t);
      if (d < dt) dt = d, cand = static_cast<int>(j);
    }
    if (cand < 0 || dt > tolerance) continue;
    const int g = order[cand];
    if (dt < best[g].first) best[g] = {dt, static_cast<int>(e)};
  }
  std::vector<TimeMatch> out;
  for (int g : order)
    if (best[g].second >= 0) out.push_back({best[g].second, g});
  return out;
}

}  // namespace dymslam
