// Multi-motion segmentation of one tracked frame: rigid motions of the features'
// 3D-3D correspondences (previous -> current camera frame), fitted with the
// multi-model engine; the cluster that is the ego-motion is label 0 (static).
// Thread-free; deterministic.
#pragma once

#include <cstdint>
#include <deque>
#include <unordered_map>
#include <optional>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/segmentation/rigid_motion.h"
#include "dymslam/segmentation/segmentation_params.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

struct MotionCluster {
  int label = 0;                   // 0: static (ego-motion), 1..: other motions of this frame
  SE3 T_cur_prev = SE3::Identity();  // maps previous-camera points of the cluster to the current camera
  std::vector<int> features;       // feature indices (inliers of the motion)
  double rms_px = 0;               // reprojection RMS of the inliers
  int baseline_frames = 1;         // T_cur_prev maps the camera frame this many frames back
};

struct SegmentationResult {
  std::uint64_t frame_index = 0;
  std::vector<int> labels;              // per feature: cluster label, -1 outlier / no 3D-3D data
  std::vector<MotionCluster> clusters;  // ordered by label; clusters[0] is static when has_static
  bool has_static = false;
  int n_candidates = 0;                 // features with both 3D points
  int n_clustered = 0;                  // of these, clustered by linkage directly (<= max_points)
  std::vector<char> drifting;           // per feature: its track drifts (empty: test not run)
  int n_drifting = 0;                   // candidates whose tracks drift (multi-frame test)
  int baseline_frames = 1;               // the first pass's motions map the frame this many frames back to this one
  int n_long_candidates = 0;             // features the long-baseline passes segmented (sum)
  double time_ms = 0;
};

class MotionSegmenter {
 public:
  explicit MotionSegmenter(SegmentationParams params = {});

  // Stateful form: the camera's own motion prior is the change of frame.T_world_camera
  // since the previous frame. With params.baseline_frames = K > 1 the correspondences are
  // taken along the tracks from the frame K back (when this segmenter saw it), so the
  // motions span K frames (SegmentationResult::baseline_frames); otherwise from the
  // tracker's previous-frame association.
  SegmentationResult segment(const TrackedFrame& frame, const StereoRig& rig);
  // Explicit prior T_cur_prev of the camera (nullopt: none; the largest cluster is static).
  SegmentationResult segment(const TrackedFrame& frame, const StereoRig& rig,
                             const std::optional<SE3>& camera_T_cur_prev);
  // Same, with per-feature flags of tracks known to move (multi-frame drift test, or
  // null): these are never static, and a moving cluster made mostly of them keeps the
  // members that the ego-motion explains as well (slow objects).
  SegmentationResult segment(const TrackedFrame& frame, const StereoRig& rig,
                             const std::optional<SE3>& camera_T_cur_prev, const std::vector<char>* drifting);
  // Multi-frame world-position drift of the features' tracks (stateful; called by
  // segment(frame, rig)): per feature 1 when the track's world position, over the last
  // params.drift_frames frames, moves with a velocity that is significant (weighted
  // least-squares slope, stereo noise sigma_Z = Z^2/bf * drift_sigma_px) at the
  // drift_z level. Updates the track histories with this frame.
  std::vector<char> updateDrift(const TrackedFrame& frame, const StereoRig& rig);
  void reset();
  // A long-baseline pass on `res`, correspondences L frames back (see
  // SegmentationParams::long_baseline_frames, mid_baseline_frames); slow_only: only motions
  // apart from the ego-motion by less than the inlier threshold per frame are taken.
  void addLongBaselineClusters(const TrackedFrame& frame, const StereoRig& rig, std::uint64_t L, bool slow_only,
                               SegmentationResult* res) const;
  const SegmentationParams& params() const { return params_; }

 private:
  SE3 refitPart(const RigidMotionFamily& fam, const StereoRig& rig, const std::vector<int>& part,
                const ModelParams& cluster_model, const std::vector<Eigen::Vector3d>& p_prev,
                const std::vector<Eigen::Vector3d>& obs) const;
  std::vector<std::vector<int>> splitSpatially(const std::vector<int>& pts, const std::vector<Eigen::Vector3d>& obs) const;

  struct PastFrame {
    std::uint64_t index = 0;
    SE3 T_world_camera = SE3::Identity();
    std::unordered_map<long, Eigen::Vector3d> p_cam;  // track -> 3D in that camera frame
  };

  struct TrackSample {
    std::uint64_t index = 0;
    Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
    double z = 0;
  };
  struct TrackHistory {
    std::deque<TrackSample> samples;  // oldest first
  };

  SegmentationParams params_;
  std::unordered_map<long, TrackHistory> tracks_;
  bool has_prev_ = false;
  std::uint64_t prev_index_ = 0;
  std::deque<PastFrame> history_;  // oldest first
};

}  // namespace dymslam
