// The dense-fusion stage's processor: per keyframe dense stereo, superpixels with
// depth, labels, the static background map and the object models; per frame the
// label mask. Writes masks/%06d.png as frames come and the PLY maps every few
// keyframes and at the end (files replaced atomically). Thread-free.
#pragma once

#include <deque>
#include <map>
#include <set>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/profiler.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/dense_params.h"
#include "dymslam/dense/boundary_refine.h"
#include "dymslam/dense/motion_check.h"
#include "messages.h"

namespace dymslam {

class StereoDepth;
class FrameLabeler;
class StaticVoxelMap;
class ObjectModel;
struct Superpixels;
struct LabelledPoint;

struct DenseStageOptions {
  std::string output_dir;   // masks/, static_map.ply, objects/<id>/model.ply, scene/
  int save_every_keyframes = 10;  // also write the PLY maps every n keyframes (0: only at the end)
  int scene_every_frames = 0;     // write scene/%06d.ply (static map + placed models) every n frames
  int keyframe_gap = 5;           // fuse a tracking keyframe only this many frames after the last fused one
};

class DenseStage {
 public:
  DenseStage(const StereoRig& rig, const DenseParams& params, DenseStageOptions options, Profiler* profiler);
  ~DenseStage();
  DenseStage(const DenseStage&) = delete;
  DenseStage& operator=(const DenseStage&) = delete;

  // Processes one frame (throws std::runtime_error when an output cannot be written).
  void process(const FrameMsg& msg);
  // Writes static_map.ply and every objects/<id>/model.ply.
  void saveMaps();

  std::size_t staticMapPoints() const;
  int keyframes() const { return keyframes_; }

 private:
  void fuseKeyframe(const FrameMsg& msg, const cv::Mat& depth, const cv::Mat& labels);
  std::map<int, cv::Mat> projectedMasks(const FrameMsg& msg) const;
  void writeScene(const FrameMsg& msg);
  // Keyframes: each object's pixels outside the box of its points (+ margin) become static.
  void cropToObjectExtents(const FrameMsg& msg, const cv::Mat& depth, cv::Mat* labels) const;
  struct PastFrame;
  struct KeptMask;
  // Keyframes: the motion models of the photometric checks against an earlier frame: the
  // static world first, then each object (or only object `only`) with a pose there, its motion
  // refined by direct alignment of its pixels in `labels`.
  std::vector<MotionModelWarp> motionModels(const FrameMsg& msg, const cv::Mat& grey, const cv::Mat& depth,
                                            const cv::Mat& labels, const PastFrame& prev, int only = -1) const;
  // The superpixel motion check (returns the number of superpixels relabelled).
  int motionCheck(const std::vector<MotionModelWarp>& models, const cv::Mat& grey, const cv::Mat& depth,
                  const Superpixels& sp, const cv::Mat& grey_prev, std::vector<int>* sp_labels) const;
  // The pixel-level check of each object's outline against the nearest frame (from
  // motion_check_gap up to boundary_max_gap back) in which it had moved boundary_min_motion_px
  // against the static world. Returns the pixels changed.
  int refineBoundaries(const FrameMsg& msg, const cv::Mat& bgr, const cv::Mat& grey, const cv::Mat& depth,
                       cv::Mat* labels) const;
  // The earlier frame object o's outline is checked against (none or one): the nearest one
  // (from motion_check_gap back) in which it had moved boundary_min_motion_px against the
  // static world; when it moved less in all, the one it moved most since.
  std::vector<OutlineView> outlineViews(const FrameMsg& msg, const ObjectObservation& o, const cv::Mat& grey,
                                        const cv::Mat& depth, const cv::Mat& labels) const;
  // The frame n back (the oldest kept when fewer), or null when none is kept.
  const PastFrame* framesBack(int n) const;
  void remember(const FrameMsg& msg, cv::Mat grey);
  // Keeps this frame's mask for the back-fill (`warped`: the objects whose region in it came
  // from a keyframe mask).
  void keepMask(const FrameMsg& msg, const cv::Mat& labels, const std::set<int>& warped, const cv::Mat& grey);
  // Keyframe: the recovered poses of object o in the kept frames not yet warped, each refined
  // by direct alignment of its pixels here (labels, depth) with that frame's image: the
  // recovered poses come from few, short tracks and turn too little.
  // A refined pose is kept only when more of the keyframe pixels (points_object, values) land
  // on their own grey level with it.
  void alignEarlierPoses(const FrameMsg& msg, const ObjectObservation& o, const cv::Mat& grey, const cv::Mat& depth,
                         const cv::Mat& labels, const std::vector<Eigen::Vector3f>& points_object,
                         const std::vector<float>& values);
  // Object `id`'s keyframe points into the kept masks of the frames before `index` where it has
  // a pose and was not yet warped; rewrites them. Returns those frames.
  // `check_outline`: with the outline check (mask_backfill_outline_frames).
  std::set<std::uint64_t> backfillMasks(int id, const std::vector<Eigen::Vector3f>& points_object,
                                        const std::vector<float>& values, std::uint64_t index, bool check_outline);
  // The back-filled masks of the objects in refresh_ drawn again from their keyframe pixels so
  // far (after a fusion).
  void refreshBackfill();
  // The outline check of object `id`'s back-filled region in kept frame f against the kept
  // frame motion_check_gap before (or after); returns the pixels changed.
  int outlineBackfilled(std::uint64_t f, int id, KeptMask* k);
  BoundaryRefineOptions boundaryOptions() const;
  // A kept mask changed by the back-fill: its holes filled, written again.
  void rewriteMask(std::uint64_t index, cv::Mat* labels) const;
  // Keyframe points of an object moved into a frame: its mask there.
  cv::Mat warpedMask(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object) const;
  // ... less the pixels behind a keyframe's static surface (world points) seen from that camera
  // (for a frame before that keyframe: an object coming out from behind something).
  cv::Mat warpedMaskBehindStatic(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object,
                                 const std::vector<Eigen::Vector3f>& static_world, const SE3& T_camera_world) const;
  // Keyframe: keeps each object's labelled pixels (and back-fills earlier masks); other frames:
  // replaces each object's region by its keyframe pixels moved with its pose. Returns the
  // objects whose region now comes from a keyframe mask.
  // (grey: the frame's motionCheckImage, for the photometric test; may be empty)
  std::set<int> warpKeyframeMasks(const FrameMsg& msg, bool keyframe, const cv::Mat& depth, const cv::Mat& grey,
                                  cv::Mat* labels);

  StereoRig rig_;
  DenseParams params_;
  DenseStageOptions options_;
  Profiler* profiler_;
  std::unique_ptr<StereoDepth> depth_;
  std::unique_ptr<FrameLabeler> labeler_;
  std::unique_ptr<StaticVoxelMap> static_map_;
  std::map<int, std::unique_ptr<ObjectModel>> models_;
  std::vector<Eigen::Vector3f> static_points_;  // the last keyframe's static pixels with depth (world)
  struct KeyframeMask {
    std::uint64_t index = 0;
    std::vector<Eigen::Vector3f> points_object;  // the object's keyframe pixels, object frame
    std::vector<float> values;                   // and their grey levels (warp_photo_max_diff > 0)
  };
  std::map<int, KeyframeMask> keyframe_masks_;  // by object id
  // Object id's keyframe pixels when recent enough (warp_max_age) to be moved into frame
  // `index` (or null).
  const std::vector<Eigen::Vector3f>* usableKeyframeMask(int id, std::uint64_t index) const;
  // Off keyframes: whether the superpixel labels can matter. Every object that features vote
  // for gets its region from its keyframe mask moved into the frame (replacing what the votes
  // gave it); without such votes everything is static.
  bool labelsNeedSuperpixels(const FrameMsg& msg, const std::vector<LabelledPoint>& points) const;
  struct PastFrame {
    std::uint64_t index = 0;
    cv::Mat grey;  // motionCheckImage
    SE3 T_world_camera;
    std::map<int, SE3> T_world_object;
  };
  std::deque<PastFrame> past_;  // the last max(motion_check_gap, boundary_max_gap) frames, oldest first
  struct KeptMask {
    cv::Mat labels;  // CV_32S, as written
    SE3 T_world_camera;
    std::map<int, SE3> T_world_object;  // objects with a pose there (recovered ones included)
    std::set<int> warped;               // objects whose region came from a keyframe mask
    cv::Mat grey;                       // CV_8U motionCheckImage (warp_photo_max_diff > 0)
    cv::Mat left, right;                // the input pair (mask_backfill_outline_frames)
  };
  std::map<std::uint64_t, KeptMask> kept_masks_;  // the last mask_backfill_frames frames
  std::map<int, std::uint64_t> first_output_;     // object id -> the first frame it came with
  bool young(int id, std::uint64_t index) const;  // within object_min_age_frames of that
  std::map<int, bool> backfill_pending_;          // objects with recovered poses awaiting a keyframe mask (true: new ones)
  struct Refresh {
    std::uint64_t before = 0;  // the keyframe that back-filled them
    int left = 0;              // keyframes left to redraw them at
    std::set<std::uint64_t> frames;              // the back-filled frames
    std::vector<Eigen::Vector3f> points_object;  // its keyframe pixels so far (object frame)
    std::vector<float> values;                   // and their grey levels (or empty)
    std::vector<Eigen::Vector3f> static_world;   // the back-filling keyframe's static pixels (world)
  };
  std::map<int, Refresh> refresh_;  // by object id
  int keyframes_ = 0;
  long long last_fused_ = -1;
};

}  // namespace dymslam
