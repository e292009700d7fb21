// Parameters of the local mapper (keyframe insertion, point creation / fusion /
// culling, local bundle adjustment). Keys "LocalMapping.<name>" in the settings file.
#pragma once

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"
#include "dymslam/mapping/local_bundle_adjuster.h"

namespace dymslam {

struct LocalMapperParams {
  // --- point creation (from stereo features with valid depth) ---
  double min_depth = 0.3;            // metres
  double max_depth = 40.0;
  double octave_scale = 1.2;         // pixel sigma of an observation = octave_scale^octave

  // --- fusion of duplicates (projection into the new keyframe) ---
  bool fuse = true;
  double fuse_radius = 3.0;          // search radius in sigmas of the keyframe's observation
  int fuse_max_hamming = 50;         // descriptor distance threshold

  // --- culling ---
  int cull_min_observers = 2;        // points seen by fewer keyframes ...
  int cull_after_keyframes = 3;      // ... this many keyframes after their creation are erased
  bool cull_keyframes = true;        // erase redundant window keyframes
  double kf_redundant_ratio = 0.9;   // redundant: this share of its points ...
  int kf_redundant_observers = 3;    // ... seen by at least this many other keyframes

  // --- local bundle adjustment ---
  bool ba = true;
  int window_size = 5;
  int ba_iterations = 5;             // per pass (two passes: robust, then without outliers)
  double ba_time_budget_ms = 60;     // 0: no limit
  int ba_threads = 1;
  bool ba_dense_schur = false;       // see BaParams::dense_schur

  // Reads "LocalMapping.<name>" keys present in `node` (the root of a settings file);
  // reports every bad value at once. Unknown keys are ignored.
  Status load(const cv::FileNode& node);
  // Checks every value; the message names every bad one.
  Status check() const;
  BaParams baParams() const;
};

}  // namespace dymslam
