// Object tracking over time on top of MotionSegmenter: gives the frame's motion
// clusters persistent object ids (>= 1, never reused) by weighted votes of their
// feature tracks over the previous frame and the last keyframes, re-identifies
// objects that left the view (track ids, or the predicted position of their
// centroid), and keeps a pose T_world_object per object:
//   first sight:  T_cam_obj = [I | centroid of its points in the camera frame]
//   afterwards:   T_cam_obj(t) = M_cur_prev * T_cam_obj(t-1), refined against the object's
//                 stored points (object frame) by stereo reprojection, and
//                 T_world_object(t) = T_world_camera(t) * T_cam_obj(t).
// Thread-free; deterministic.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/segmentation_params.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

struct ObjectObservation {
  int id = 0;                              // >= 1
  SE3 T_world_object = SE3::Identity();
  SE3 T_camera_object = SE3::Identity();
  SE3 T_cur_prev = SE3::Identity();        // camera-relative motion of the object this frame
  int n_inliers = 0;
  std::vector<int> features;               // feature indices of the frame
  bool first_sight = false;                // the object got its id in this frame
  bool reacquired = false;                 // seen again after frames without it
};

struct ObjectFrameResult {
  std::uint64_t frame_index = 0;
  std::vector<ObjectObservation> objects;  // ordered by id
  std::vector<int> feature_labels;         // per feature: 0 static, id, -1 unknown
  std::map<long, int> track_labels;        // track_id -> 0 static / object id (for the tracker)
};

class ObjectTracker {
 public:
  explicit ObjectTracker(SegmentationParams params = {});

  ObjectFrameResult update(const TrackedFrame& frame, const SegmentationResult& seg, const StereoRig& rig);

  int numObjects() const { return static_cast<int>(objects_.size()); }
  void reset();

 private:
  struct StoredPoint {
    Eigen::Vector3d p_obj;
    int n = 0;
    std::uint64_t last_seen = 0;
  };
  struct ObjectState {
    int id = 0;
    bool initialised = false;
    SE3 T_co = SE3::Identity();
    SE3 T_wo = SE3::Identity();
    std::uint64_t last_seen = 0;
    Eigen::Vector3d c_world = Eigen::Vector3d::Zero();   // centroid of the last inliers
    Eigen::Vector3d v_world = Eigen::Vector3d::Zero();   // its velocity per frame
    std::deque<std::pair<std::uint64_t, Eigen::Vector3d>> c_history;  // recent centroids (newest last)
    std::unordered_map<long, StoredPoint> points;
  };
  struct Snapshot {
    std::uint64_t index = 0;
    bool keyframe = false;
    std::unordered_map<long, int> labels;  // track -> 0 / object id
  };
  struct Candidate {
    std::unordered_set<long> tracks;
    Eigen::Vector3d c_world = Eigen::Vector3d::Zero();
    int count = 0;
  };

  void updatePose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats, const SE3& M,
                  const StereoRig& rig, bool consecutive);
  void initPose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats);
  void storePoints(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats);

  SegmentationParams params_;
  std::deque<Snapshot> history_;  // newest first
  std::vector<ObjectState> objects_;
  std::vector<Candidate> candidates_;
  int next_id_ = 1;
  bool has_prev_ = false;
  std::uint64_t prev_index_ = 0;
};

}  // namespace dymslam
