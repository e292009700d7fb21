// Stereo visual odometry front-end: features, stereo matching, association with
// the previous frame, robust pose against a small local map of track points.
// Not thread-safe (one Tracker per pipeline thread); deterministic.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "dymslam/core/profiler.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/tracking/tracker_params.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

class FeatureExtractor;

class Tracker {
 public:
  // `rig` and `params` should have passed check(); the profiler (may be null) gets the
  // stages track.features, track.stereo, track.temporal, track.pose, track.total.
  Tracker(const StereoRig& rig, TrackerParams params, Profiler* profiler = nullptr);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // Input colour (BGR) or gray, size of the rig. Never throws on blank/black images:
  // such frames are kLost and keep the constant-velocity prediction.
  TrackedFrame track(const StereoFrame& frame);

  // Feedback from segmentation: label per track_id (0 = static). Tracks with a non-zero
  // label are not used for the pose from then on; a label of 0 clears an earlier one.
  void setStaticLabels(const std::map<long, int>& labels);
  // How many tracks hold a label (those of the last frame, and ended ones that may be continued).
  std::size_t numLabels() const { return labels_.size(); }
  // Map points refined by the local bundle adjustment (track id -> p_world): points the
  // tracker still holds take the refined position from the next frame on.
  void applyMapPoints(const std::unordered_map<long, Eigen::Vector3d>& points);

  const TrackerParams& params() const { return params_; }
  std::size_t mapSize() const { return map_.size(); }

 private:
  struct MapPoint {
    Eigen::Vector3d p_world;
    // Fused stereo observations: weighted mean with weights ~ 1 / sigma_depth^2 (isotropic;
    // a full-covariance fusion lets the camera's drift leak into the lateral positions and
    // measured worse on dev_corridor).
    double weight = 0;
    int n_inlier = 0;
    int outlier_streak = 0;
    std::uint64_t last_seen = 0;
    std::array<std::uint8_t, 32> descriptor;  // latest descriptor
  };

  void extractAndMatchStereo(const cv::Mat& left, const cv::Mat& right, TrackedFrame* out);
  // Boxes of the previous frame's features labelled with each object (at least 5; their 10th
  // to 90th percentiles), grown by focus_margin_px; for the right image, widened by the
  // features' disparities.
  void focusBoxes(std::vector<cv::Rect>* left, std::vector<cv::Rect>* right) const;
  void associateTemporal(const SE3& T_cur_prev_pred, double radius, TrackedFrame* out);
  void refineTracksKlt(TrackedFrame* out) const;
  // Features without a match in the previous frame continue recently ended tracks
  // (TrackerParams::track_recovery_frames); then the tracks that ended in the previous frame
  // join the recently ended ones. Returns the number of tracks continued.
  int recoverTracks(const SE3& T_cw_pred, TrackedFrame* out);
  bool estimateAndRefine(const SE3& T_cw_pred, bool ransac, TrackedFrame* out, SE3* T_cw);
  int searchLocalMap(const SE3& T_cw, TrackedFrame* out);
  void updateMap(const SE3& T_cw, bool pose_ok, bool keyframe, TrackedFrame* out);

  StereoRig rig_;
  TrackerParams params_;
  Profiler* profiler_;
  std::unique_ptr<FeatureExtractor> extractor_;

  bool has_prev_ = false;
  TrackedFrame prev_;
  SE3 T_cw_prev_ = SE3::Identity();     // camera <- world of the previous frame
  SE3 velocity_ = SE3::Identity();      // T_cur_prev of the last step
  std::unordered_map<long, MapPoint> map_;
  std::map<long, int> labels_;
  // Live tracks whose map point was dropped as a repeated outlier (likely on a moving
  // object): they get no new map point while the track lasts.
  std::unordered_set<long> dynamic_tracks_;
  struct EndedTrack {
    long track_id = -1;
    std::uint64_t last_index = 0;  // the frame it was last seen in
    Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
    std::array<std::uint8_t, 32> descriptor;
  };
  std::vector<EndedTrack> ended_;  // recently ended tracks with depth (oldest first)
  long next_track_id_ = 0;
  int frames_since_kf_ = 0;
  int lost_streak_ = 0;                  // consecutive lost frames
  int map_index_ = 0;
  SE3 anchor_ = SE3::Identity();         // pose of the first frame of the current map (camera <- world)
  int kf_tracked_ = 0;
};

}  // namespace dymslam
