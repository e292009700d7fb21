// Object tracking over time on top of MotionSegmenter: gives the frame's motion
// clusters persistent object ids (>= 1, never reused) by weighted votes of their
// feature tracks over the previous frame and the last keyframes, re-identifies
// objects that left the view (track ids, or the predicted position of their
// centroid), and keeps a pose T_world_object per object:
//   first sight:  T_cam_obj = [I | centroid of its points in the camera frame]
//   afterwards:   T_cam_obj(t) = M_cur_prev * T_cam_obj(t-1), refined against the object's
//                 stored points (object frame) by stereo reprojection, and
//                 T_world_object(t) = T_world_camera(t) * T_cam_obj(t).
// A new object that moves with a reported one next to it is a part of it (merged into it
// before it is reported). Thread-free; deterministic.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_ba.h"
#include "dymslam/segmentation/object_matching.h"
#include "dymslam/segmentation/object_photometric.h"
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
  bool persisted = false;                  // no motion cluster this frame: kept by its labelled tracks
  // Not seen this frame (up to coast_frames after it was last seen, moving steadily): the
  // pose is its constant-velocity prediction, and it has no features.
  bool predicted = false;
  // First sight or seen again: its poses in the frames before (since it was last seen),
  // recovered from the recent samples of its feature tracks, and, seen again after a short
  // gap, interpolated over the rest of the gap (oldest first; frame index, T_world_object).
  std::vector<std::pair<std::uint64_t, SE3>> earlier;
  // Keyframes only: extent of its stored points seen at least 3 times (object frame; 2nd to
  // 98th percentile per axis); has_extent false when it has fewer than 10 such points.
  Eigen::Vector3d extent_min = Eigen::Vector3d::Zero(), extent_max = Eigen::Vector3d::Zero();
  bool has_extent = false;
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
  struct ObjectState {
    int id = 0;
    bool initialised = false;
    SE3 T_co = SE3::Identity();
    SE3 T_wo = SE3::Identity();
    std::uint64_t last_seen = 0;
    Eigen::Matrix3d w_rot = Eigen::Matrix3d::Identity();  // last frame-to-frame rotation (world)
    std::uint64_t last_cluster = 0;                      // last frame with a motion cluster of it
    Eigen::Vector3d c_world = Eigen::Vector3d::Zero();   // centroid of the last inliers
    Eigen::Vector3d v_world = Eigen::Vector3d::Zero();   // its velocity per frame
    std::deque<std::pair<std::uint64_t, SE3>> c_history;  // recent world poses (newest last)
    ObjectPoints points;  // by track id
    std::deque<ObjectWindowFrame> window;  // recent frames for the object's local BA
    std::deque<std::pair<std::uint64_t, SE3>> T_co_history;  // recent camera-relative poses (newest last)
    bool reported = false;  // it has moved (report_min_*) and is in the output
    SE3 T_wo_first = SE3::Identity();                     // its first pose
    std::deque<std::pair<std::uint64_t, SE3>> held;       // its poses not reported yet (oldest first)
    std::uint64_t first_index = 0;                        // the frame of its first pose
    int frames_seen = 0;                                  // frames with a pose of its own (not back-filled)
    std::uint64_t first_seen = 0;                         // the frame it was first seen in
    int surface_frames = 0;                               // report attempts found on a static surface
    bool static_region = false;                           // it did not move in time: never reported
    std::optional<std::uint64_t> last_output;             // the last frame it is in the output for
    std::optional<std::pair<std::uint64_t, SE3>> photo_motion;  // frame, its T_prev_cur by direct alignment
    double last_seen_time = 0;                            // the timestamp of last_seen (s)
    bool absorbed = false;  // continued by a newer object (it took the id): gone at the end of the frame
    // v_world over its last up to 10 poses (stereo depth noise makes one step too noisy; of
    // the pose's origin: it is refined against the stored points and less noisy).
    void updateVelocity() {
      if (c_history.size() < 2) return;
      const auto& [i0, c0] = c_history[c_history.size() > 10 ? c_history.size() - 10 : 0];
      const auto& [i1, c1] = c_history.back();
      if (i1 > i0) v_world = (c1.translation() - c0.translation()) / static_cast<double>(i1 - i0);
    }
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
    std::uint64_t last = 0;  // the frame it was last seen in
  };

  // Returns the features whose stored points fit the new pose (empty when the pose could
  // not be refined on stored points).
  std::vector<int> updatePose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats, const SE3& M,
                              const StereoRig& rig, bool consecutive, const std::vector<char>& claimed);
  void gateDepth(const TrackedFrame& frame, std::vector<int>* feats) const;
  // An object's features fall into parts linked in the image (coherence_radius_px, agreeing
  // disparity); parts smaller than coherence_min_share of the main one (the most features of
  // its motion clusters) are dropped: tracks of another surface that joined it (by growth, or
  // a cluster bridged to them by a few features) do not stay and grow there.
  void gateConnected(const TrackedFrame& frame, const std::vector<char>& from_cluster, std::vector<int>* feats) const;
  // Seen in the frame before too: the motion since is refined by direct alignment of the
  // object's pixels (object_photometric.h; T_co_prev is its pose in the frame before): the
  // pose starts from it and the window BA gets it as a measured motion.
  void refinePhotometric(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats,
                         const SE3& T_co_prev, const StereoRig& rig) const;
  // Seen in the frame before but with too few features to persist on now: the same direct
  // alignment, its region given by the stored points (seen in the last persist_pixel_age
  // frames) projected with the predicted pose T_co_pred. True (pose and measured motion set)
  // when enough of its pixels align and the static world does not explain most of them.
  bool trackByPixels(ObjectState* obj, const TrackedFrame& frame, const SE3& T_co_pred, const SE3& T_co_prev,
                     const StereoRig& rig) const;
  // Direct alignment of the region of the given image points and disparities, from T_co_prev
  // (the pose in the frame before) and T_start (motion current -> previous camera frame);
  // nullopt when it could not run (its ok: whether the refinement moved from the start).
  std::optional<ObjectAlignResult> alignPixels(const ObjectState& obj, const TrackedFrame& frame,
                                               const std::vector<cv::Point2f>& pts, const std::vector<float>& disp,
                                               const SE3& T_co_prev, const SE3& T_start, const StereoRig& rig,
                                               const std::vector<SE3>& other_starts = {}) const;
  // Returns the keys of the points dropped as outliers of the solve.
  std::vector<long> adjustWindow(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats, const StereoRig& rig);
  SE3 predictWorldPose(const ObjectState& obj, std::uint64_t frame_index) const;
  std::optional<Eigen::Vector3d> clusterVelocity(const TrackedFrame& frame, const MotionCluster& mc) const;
  // How far apart (median, pixels) the motions of clusters a and b put a's points over the
  // longer of their baselines (both as world velocities per frame); -1 where a camera pose
  // is unknown.
  double motionDisagreementPx(const TrackedFrame& frame, const StereoRig& rig, const MotionCluster& a,
                              const MotionCluster& b) const;
  // The same for a cluster and an object's own motion over its last poses (3 at least; -1:
  // unknown); static_distance (optional): the same for the cluster and the static world.
  double objectMotionDisagreementPx(const TrackedFrame& frame, const StereoRig& rig, const MotionCluster& mc,
                                    const ObjectState& obj, double* static_distance = nullptr) const;
  // A cluster's world motion over its baseline (world(t - L) -> world(t)).
  std::optional<SE3> clusterWorldMotion(const TrackedFrame& frame, const MotionCluster& mc) const;
  // Median image distance (px) the per-frame velocities of motions Wa (over La frames) and Wb
  // (over Lb) put between the features' points over the longer baseline (-1: no points).
  double disagreementPx(const TrackedFrame& frame, const StereoRig& rig, const std::vector<int>& feats, const SE3& Wa,
                        double La, const SE3& Wb, double Lb) const;
  // Unlabelled features near the seeds (image u, v and depth: the object's features, or for
  // one tracked by its pixels its stored points at its new pose) that move with the object.
  void growFeatures(const TrackedFrame& frame, const StereoRig& rig, const ObjectState& obj,
                    const std::vector<char>& claimed, const std::vector<int>& labels,
                    const std::vector<Eigen::Vector3d>& seeds, std::vector<int>* feats) const;
  // Seeds of growFeatures from the object's features / from its stored points (persist_pixel_age).
  static std::vector<Eigen::Vector3d> featureSeeds(const TrackedFrame& frame, const std::vector<int>& feats);
  // (stored points seen in the last persist_pixel_age frames, placed with T_co, in the image)
  std::vector<Eigen::Vector3d> pointSeeds(const ObjectState& obj, const SE3& T_co, std::uint64_t frame_index,
                                          const StereoRig& rig) const;
  void recordTracks(const TrackedFrame& frame);
  // Whether `o` goes into the output: once the object's points (its features of this
  // frame) have moved report_min_motion_m (median), and report_min_motion_px in the image,
  // from where its first pose put them; the frame that shows it also carries the poses held
  // back before (in o->earlier, as a first sight).
  bool reportWhenMoved(ObjectState* obj, const TrackedFrame& frame, const StereoRig& rig, const std::vector<int>& labels,
                       ObjectObservation* o) const;
  bool onStaticSurface(const TrackedFrame& frame, const std::vector<int>& labels, const std::vector<int>& feats) const;
  void coast(const TrackedFrame& frame, ObjectFrameResult* out);
  // The id `from` becomes `to` in this frame's feature labels and in the history snapshots.
  void relabel(int from, int to, std::vector<int>* feature_labels);
  void initPose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats);
  void storePoints(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats);
  std::vector<std::pair<std::uint64_t, SE3>> earlierPoses(const ObjectState& obj, const TrackedFrame& frame,
                                                          const std::vector<int>& feats, const StereoRig& rig,
                                                          std::optional<std::uint64_t> last_seen) const;
  // One step back by the object's pixels (backfill_by_pixels): its pose *T_co in frame j from its
  // pose in j + 1 (and in j + 2, for the constant-velocity start; else at rest), aligning its
  // pixels in j + 1 (pts/disp_next, with its stored points placed there) onto frame j, from
  // both starts. pts/disp_next: carried into frame j afterwards.
  bool earlierPoseByPixels(const ObjectState& obj, std::uint64_t j, const SE3& T_co_next,
                           const std::optional<SE3>& T_co_after, const StereoRig& rig,
                           std::vector<cv::Point2f>* pts_next, std::vector<float>* disp_next, SE3* T_co) const;
  // A recovered earlier pose *T_co of frame j refined by direct alignment of the object's pixels
  // in frame j + 1 (its points there pts_next, disp_next; its pose there T_co_next) onto frame j.
  void refineEarlierPhotometric(std::uint64_t j, const StereoRig& rig, const std::vector<cv::Point2f>& pts_next,
                                const std::vector<float>& disp_next, const SE3& T_co_next, SE3* T_co) const;
  // Seen again after a gap: the frames between `last` (pose T_wo_last) and the first recovered
  // earlier pose (or `now`) get poses interpolated between the two (slerp, linear), put in
  // front of `earlier`, when there are at most gap_fill_frames of them and the velocity over
  // the gap is within gap_fill_max_velocity_change_m of v_before (m/frame, before the gap).
  void fillGap(const SE3& T_wo_last, std::uint64_t last, const Eigen::Vector3d& v_before, std::uint64_t now,
               const SE3& T_wo_now, std::vector<std::pair<std::uint64_t, SE3>>* earlier) const;

  // Continuation (SegmentationParams::continue_*): the index in objects_ of a reported object,
  // lost now, whose occupied space holds the points of `o` (obj, about to be reported for the
  // first time) where both are compared (old's last pose, if obj has a pose in that frame,
  // else old's predicted pose at obj's first frame), -1 if none; *X: obj's frame in old's.
  int continuationOf(const ObjectState& obj, const ObjectObservation& o, const TrackedFrame& frame,
                     const StereoRig& rig, SE3* X) const;
  // obj (and o, its observation) takes the id of `old`: its poses in old's frame (X: old <-
  // obj), old's points join its own, and old is absorbed.
  void continueAs(ObjectState* old, const SE3& X, ObjectState* obj, ObjectObservation* o) const;

  using PoseMap = std::map<std::uint64_t, SE3>;  // T_world_object by frame index
  struct MotionFit {
    int n = 0;  // points measured
    // median image error (px) of where each point's track sample, up to
    // duplicate_window_frames back (2 at least), is taken by: the object's own poses, the
    // static world, the other object's poses (infinity when none is measured)
    double own_px = 0, static_px = 0, other_px = 0;
  };
  // How the motion of `o` (its poses in o.earlier and this frame), the static world and
  // another object's poses (`other`, with this frame's) explain o's points in this frame.
  MotionFit motionFit(const ObjectObservation& o, const TrackedFrame& frame, const StereoRig& rig,
                      const PoseMap& other) const;
  // The id of an object in `out` (reported, seen in this frame, near) whose motion since up
  // to duplicate_window_frames back explains the points of `o` (an object about to be reported
  // for the first time): within duplicate_max_px (or 1.5 times o's own error), and at most half
  // the error of the static world; -1 if none.
  int duplicateOf(const ObjectObservation& o, const TrackedFrame& frame, const StereoRig& rig,
                  const ObjectFrameResult& out) const;

  SegmentationParams params_;
  std::deque<Snapshot> history_;  // newest first
  std::vector<ObjectState> objects_;
  std::vector<Candidate> candidates_;
  std::map<std::uint64_t, SE3> camera_poses_;  // recent T_world_camera by frame index
  std::unordered_map<long, std::deque<std::pair<std::uint64_t, Eigen::Vector3d>>> track_history_;  // p_cam, oldest first
  int next_id_ = 1;
  bool has_prev_ = false;
  std::uint64_t prev_index_ = 0;
  struct Images {
    cv::Mat left, right;  // CV_8UC1
  };
  std::map<std::uint64_t, Images> images_;  // the recent frames' images (photometric_pose), by frame index
  const Images* imagesAt(std::uint64_t index) const;
};

}  // namespace dymslam
