// One estimated object id per ground-truth object id, greedy by score.
#pragma once

#include <map>
#include <vector>

#include "dymslam/eval/mask_metrics.h"
#include "dymslam/trajectory/ground_truth.h"
#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

struct AssociationCandidate {
  int gt_id = 0;
  int est_id = 0;
  double score = 0.0;  // higher is better
};

// Greedy: best score first; each gt id and each est id used at most once.
std::map<int, int> greedyAssign(std::vector<AssociationCandidate> candidates);

// Candidates from run-level mask IoU (score = IoU), IoU >= min_iou.
std::vector<AssociationCandidate> maskCandidates(const MaskOverlap& overlap, double min_iou);

// Candidates from trajectories when there are no masks: for each (gt, est) pair
// the mean distance between estimated and true object positions over frames
// matched by time (tolerance in s); score = -mean distance; pairs with fewer
// than min_common frames or a mean distance above max_mean_dist_m are dropped.
std::vector<AssociationCandidate> trajectoryCandidates(const ObjectTracks& gt,
                                                       const std::map<int, Trajectory>& est, double tolerance,
                                                       double max_mean_dist_m, int min_common = 3);

}  // namespace dymslam
