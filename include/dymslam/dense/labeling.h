// Dense motion labels from sparse feature labels: superpixel vote, k-NN fill-in
// for superpixels without features, and the projected-object-mask rule.
#pragma once

#include <map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/dense_params.h"
#include "dymslam/dense/slic.h"

namespace dymslam {

struct Feature;  // dymslam/tracking/types.h

// A labelled image point: 0 static, k > 0 object k. Negative labels are ignored.
struct LabelledPoint {
  cv::Point2f uv;
  int label = 0;
};

// The labelled points of a tracked frame's features (kp.pt, label).
std::vector<LabelledPoint> labelledPoints(const std::vector<Feature>& features);

// Label of every superpixel: the label with the most points inside it (ties: static if tied,
// else the smaller id); a superpixel without points takes the majority label of its k nearest
// voted superpixels under Superpixels::distance (ties: the nearest's label). All static when
// no point falls into any superpixel. `own_votes` (optional): per superpixel, the number of its
// own points that carry the label it got (0 for the k-NN ones).
std::vector<int> voteSuperpixelLabels(const Superpixels& sp, const std::vector<LabelledPoint>& points, int knn,
                                      std::vector<int>* own_votes = nullptr);

// Projects object-frame points into the left image (T_camera_object = T_world_camera^-1 *
// T_world_object), splats each with a radius of max(min_splat, voxel footprint / 2) px and
// closes small holes (close_kernel px, odd; 1 = none), then grows the mask by `dilate` px.
// CV_8U mask, 255 inside.
cv::Mat projectModelMask(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object,
                         const StereoRig& rig, double voxel_size, int min_splat, int close_kernel, int dilate = 0);

// The pixels labelled `label` in a keyframe's label image (CV_32S) that have depth (CV_32F
// metres, 0 = none), every `stride`-th pixel in both directions, as points of the object's
// frame: T_object_camera * back-projected pixel. Non-keyframe masks are these points
// projected with the object's pose of that frame (projectModelMask).
// With `grey` (CV_32F, the image's grey levels) and `values`, also each point's grey level.
std::vector<Eigen::Vector3f> labelPixelsInObjectFrame(const cv::Mat& labels, const cv::Mat& depth, int label,
                                                      const SE3& T_object_camera, const StereoRig& rig, int stride,
                                                      const cv::Mat& grey = cv::Mat(), std::vector<float>* values = nullptr);

// The points (object frame, with their grey levels `values` where they were seen) that land,
// with T_camera_object, within search_px of a pixel of `grey` (CV_32F or CV_8U) within max_diff
// grey levels of their own: a pixel of the static world taken into an object's mask does not move with the
// object, and lands on another part of the scene. Points without a value, or outside the image,
// are kept; all of them when max_diff <= 0, or when fewer than min_share of them match (then the
// pose is off rather than a few pixels static).
std::vector<Eigen::Vector3f> photoConsistentPoints(const std::vector<Eigen::Vector3f>& points_object,
                                                   const std::vector<float>& values, const SE3& T_camera_object,
                                                   const StereoRig& rig, const cv::Mat& grey, double max_diff,
                                                   int search_px = 1, double min_share = 0);

// Depth image (CV_32F, metres, 0 = none) of points (frame P) seen from the camera,
// T_camera_points * p: the nearest point per pixel, each splatted over (2 splat + 1)^2 px;
// with a non-empty `roi`, only inside it (0 elsewhere).
cv::Mat projectDepth(const std::vector<Eigen::Vector3f>& points, const SE3& T_camera_points, const StereoRig& rig,
                     int splat, cv::Rect roi = cv::Rect());
// Pixels of `mask` (CV_8U, 255 inside) where `occluder` depth (CV_32F, 0 = none) lies more than
// `margin` m in front of the object there (`object` depth, CV_32F; pixels without it use the
// object's median depth) leave the mask: the object moved behind something. Returns the number
// of pixels removed.
int removeOccluded(const cv::Mat& occluder, const cv::Mat& object, double margin, cv::Mat* mask);
// Replaces object `label`'s region in `labels` (CV_32S) by `mask` (CV_8U, 255 inside): its
// pixels outside the mask become static (0), static pixels inside become `label` (pixels of
// other objects are kept). Returns the number of pixels changed.
int replaceObjectRegion(const cv::Mat& mask, int label, cv::Mat* labels);

// Static pixels (0) in holes of an object's region (enclosed by it, 4-connected, not reaching
// the edge of its bounding box) of at most max_share of its area take its label; returns the
// pixels changed. Votes leave holes where features on the object were called static.
int fillObjectHoles(double max_share, cv::Mat* labels);

// The 90 % rule: a superpixel labelled k keeps k only if at least `min_inside` of its pixels lie
// inside masks[k]; objects without an entry in `masks` keep their superpixels. With
// `own_votes` (from voteSuperpixelLabels), a superpixel holding at least `keep_votes` features
// labelled k keeps k anyway: the rule is for labels spread by the k-NN vote, and a model that
// has not yet seen a part of the object (it enters the view, it turns) must not keep that
// part out of the masks it grows from. Returns the number of superpixels sent back to static.
int applyProjectedMaskRule(const Superpixels& sp, const std::map<int, cv::Mat>& masks, double min_inside,
                           std::vector<int>* labels, const std::vector<int>* own_votes = nullptr,
                           int keep_votes = 0);

// The rule's counterpart: a static superpixel with depth that lies at least `min_inside`
// inside masks[k] and whose depth is within `depth_tol` m of the depth range of object k's
// superpixels becomes k (parts of the object without features). Returns the number added.
int fillFromProjectedMasks(const Superpixels& sp, const std::map<int, cv::Mat>& masks, double min_inside,
                           double depth_tol, std::vector<int>* labels);

// Pixels labelled `label` (labels CV_32S) whose depth (CV_32F m) puts them outside the box
// [lo, hi] of the object's frame (T_object_camera * back-projected pixel) become static (0):
// a mask that spread onto the floor or the wall next to the object reaches beyond the object.
// Pixels without depth are kept. Returns the number of pixels changed.
int cropObjectToBox(const cv::Mat& depth, int label, const SE3& T_object_camera, const StereoRig& rig,
                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, cv::Mat* labels);

// Pieces (8-connected) of an object's region smaller than max_share of its largest piece and
// more than min_gap_px from it become static (0): blobs on a far wall that a few mislabelled
// superpixels carried. Returns the pixels changed (0 when max_share <= 0).
int removeStrayComponents(double max_share, double min_gap_px, cv::Mat* labels);
// Per-pixel label image (CV_32S) from superpixel labels.
cv::Mat labelImage(const Superpixels& sp, const std::vector<int>& sp_labels);

// SLIC + vote + k-NN + projected-mask rule for one frame. Thread-free; reuses buffers.
class FrameLabeler {
 public:
  explicit FrameLabeler(const DenseParams& params) : params_(params), slic_(params) {}

  struct Output {
    Superpixels superpixels;
    std::vector<int> sp_labels;
    cv::Mat labels;           // CV_32S per pixel
    int rule_reverted = 0;    // superpixels sent back to static by the projected-mask rule
    int rule_filled = 0;      // static superpixels given to an object by fillFromProjectedMasks
    double slic_ms = 0, label_ms = 0;
  };

  // depth: CV_32F metres (0 = none) or empty (colour-only superpixels, e.g. non-keyframes).
  // masks: projected object masks (object id -> CV_8U); used only if projected_mask_rule.
  Result<Output> label(const cv::Mat& bgr, const cv::Mat& depth, const std::vector<LabelledPoint>& points,
                       const std::map<int, cv::Mat>& masks = {});

 private:
  DenseParams params_;
  SlicDepth slic_;
};

}  // namespace dymslam
