// Test helpers for segmentation: misclassification error with clusters mapped to
// ground-truth classes one to one (greedy by overlap).
#pragma once

#include <algorithm>
#include <map>
#include <set>
#include <vector>

namespace dymslam::test {

// gt / est: per point class (-1 = outlier). Each estimated cluster is mapped to at most one
// ground-truth class (greedy, largest overlaps first); unmapped clusters count as outliers.
// Returns the share of points whose mapped label differs from the ground truth.
inline double misclassification(const std::vector<int>& gt, const std::vector<int>& est) {
  std::map<std::pair<int, int>, int> overlap;
  for (std::size_t i = 0; i < gt.size(); ++i)
    if (est[i] >= 0 && gt[i] >= 0) ++overlap[{est[i], gt[i]}];
  std::vector<std::pair<int, std::pair<int, int>>> pairs;
  for (const auto& [k, n] : overlap) pairs.push_back({n, k});
  std::sort(pairs.rbegin(), pairs.rend());
  std::map<int, int> map;
  std::set<int> used_gt;
  for (const auto& [n, k] : pairs)
    if (!map.count(k.first) && !used_gt.count(k.second)) {
      map[k.first] = k.second;
      used_gt.insert(k.second);
    }
  int wrong = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const int m = est[i] >= 0 && map.count(est[i]) ? map[est[i]] : -1;
    wrong += m != gt[i];
  }
  return gt.empty() ? 0.0 : static_cast<double>(wrong) / gt.size();
}

}  // namespace dymslam::test
