#include "dymslam/eval/object_association.h"

#include <algorithm>
#include <set>

#include "dymslam/eval/association.h"

namespace dymslam {

std::map<int, int> greedyAssign(std::vector<AssociationCandidate> c) {
  std::stable_sort(c.begin(), c.end(), [](const AssociationCandidate& a, const AssociationCandidate& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.gt_id != b.gt_id) return a.gt_id < b.gt_id;
    return a.est_id < b.est_id;
  });
  std::map<int, int> out;
  std::set<int> used;
  for (const auto& x : c) {
    if (out.count(x.gt_id) || used.count(x.est_id)) continue;
    out[x.gt_id] = x.est_id;
    used.insert(x.est_id);
  }
  return out;
}

std::vector<AssociationCandidate> maskCandidates(const MaskOverlap& overlap, double min_iou) {
  std::vector<AssociationCandidate> out;
  for (const auto& [key, n] : overlap.intersection) {
    const double iou = overlap.iou(key.first, key.second);
    if (n > 0 && iou >= min_iou) out.push_back({key.first, key.second, iou});
  }
  return out;
}

std::vector<AssociationCandidate> trajectoryCandidates(const ObjectTracks& gt,
                                                       const std::map<int, Trajectory>& est, double tolerance,
                                                       double max_mean_dist_m, int min_common) {
  std::vector<AssociationCandidate> out;
  for (const auto& [gid, obs] : gt) {
    std::vector<double> gt_t;
    for (const auto& o : obs) gt_t.push_back(o.t);
    for (const auto& [eid, traj] : est) {
      std::vector<double> est_t;
      for (const auto& p : traj) est_t.push_back(p.t);
      const auto matches = associateByTime(est_t, gt_t, tolerance);
      if (static_cast<int>(matches.size()) < std::max(1, min_common)) continue;
      double sum = 0;
      for (const auto& m : matches)
        sum += (traj[m.est].T.translation() - obs[m.gt].T_world_object.translation()).norm();
      const double mean = sum / matches.size();
      if (mean <= max_mean_dist_m) out.push_back({gid, eid, -mean});
    }
  }
  return out;
}

}  // namespace dymslam
