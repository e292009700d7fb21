// Measurement of the dense stage on a dev_* sequence with ground truth: GT poses, SGBM depth,
// GT masks as labels for the static map, simulated segmentation (FAST corners labelled from
// the GT masks) for the superpixel labels. Shared by dense_test and dense_benchmark.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dymslam/dense/dense_params.h"
#include "dymslam/eval/map_metrics.h"
#include "dymslam/core/ply_io.h"

namespace dymslam::test {

struct KeyframeTiming {
  int frame = 0;
  double dense_ms = 0, slic_ms = 0, label_ms = 0, fusion_ms = 0;
  double carve_ms = 0, integrate_ms = 0, objects_ms = 0;  // parts of fusion_ms
  double disp_share1 = 0, disp_density = 0;  // SGBM vs GT
};

struct DevMeasurement {
  std::vector<KeyframeTiming> keyframes;
  double disp_share1 = 0, disp_density = 0;    // over all keyframes
  std::size_t map_points = 0;                  // exported (support >= map_min_support)
  std::size_t map_voxels = 0;                  // all voxels of the hash map
  double map_ply_mb = 0, map_memory_mb = 0;
  GhostStats ghosts;
  std::map<int, double> iou_with_rule, iou_without_rule;  // keyframes, per object
  std::map<int, std::size_t> model_points;
  int rule_reverted = 0;
  double nonkf_label_ms = 0;                   // colour-only SLIC + vote on non-keyframes
  ColoredCloud static_map;
  std::map<int, ColoredCloud> models;
};

struct DevOptions {
  int keyframe_every = 5;
  int gt_every = 10;       // ghost/consistency evaluated on every n-th GT frame
  int max_frames = -1;     // -1: all
  bool verbose = false;
};

// False (with *error) when the sequence is missing or unreadable.
bool measureDevSequence(const std::string& dir, const DenseParams& params, const DevOptions& opts,
                        DevMeasurement* out, std::string* error);

}  // namespace dymslam::test
