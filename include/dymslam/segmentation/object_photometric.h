// Direct (photometric) refinement of an object's frame-to-frame motion. A few feature points,
// many of them on the silhouette, pin down a small object's translation but hardly its
// rotation (a turn and a sideways shift look alike, and noisy stereo depth of the points makes
// the fitted turn come out short). Here every textured pixel of the object takes part: the
// object's image region (the box of its features, its disparity range) gets a local dense
// disparity, smoothed over the object's own pixels, and the motion that best maps its pixels
// onto the previous image is found by Gauss-Newton on their grey levels. Pixels the static
// world's motion explains better (the ground it stands on, background inside the box) are
// dropped and the motion refined again. Thread-free; deterministic.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

struct ObjectAlignOptions {
  int margin_px = 8;              // the region: the features' box grown by this
  int search_px = 24;             // how far pixels may land outside the region (image crop)
  double disparity_percentile = 0.1;  // the features' disparity range: this and 1 - this percentile ...
  double disparity_margin = 1.0;  // object pixels: disparity within that range +- this (px) ...
  double disparity_margin_share = 0.05;  // ... or this share of their median disparity, the larger
  int smooth_px = 7;              // box window of the disparity smoothing (odd; 1: none)
  int block_size = 5;             // local stereo block
  double static_margin = 1.0;     // a pixel leaves when the static motion's grey difference is this much lower
  double min_static_flow_px = 0.5;  // ... and the two motions put it this far apart
  int min_pixels = 150;           // object pixels needed
  int max_samples = 1500;         // every 2nd pixel in x and y, or sparser to keep to about this many
  double max_shift_px = 6.0;      // the refinement may move the pixels this far (mean) from the start
};

struct ObjectAlignResult {
  bool ok = false;                         // refined (else T_prev_cur is the start)
  SE3 T_prev_cur = SE3::Identity();        // current camera frame -> previous camera frame, with the object
  int pixels = 0;                          // samples (object pixels with depth) used at the end
  int dropped_static = 0;                  // samples the static motion explained better
};

// An earlier image for the static-pixel test: there the static world's and the object's
// motions are further apart than in the frame before.
struct AlignView {
  cv::Mat gray;                        // CV_8UC1
  SE3 T_view_cur_static = SE3::Identity();  // current camera frame -> its camera frame, static world
  SE3 T_view_prev_object = SE3::Identity(); // previous camera frame -> its camera frame, with the object
};

// The image points and disparities of features (those with a stereo match and depth), as
// alignObjectPhotometric takes them.
void stereoPoints(const TrackedFrame& frame, const std::vector<int>& feats, std::vector<cv::Point2f>* points,
                  std::vector<float>* disparities);

// Image points and disparities of (u, v, depth) triples (e.g. an object's stored points placed in
// a frame), appended to points/disparities; bf: the rig's focal length times baseline.
void seedPoints(const std::vector<Eigen::Vector3d>& uvz, double bf, std::vector<cv::Point2f>* points,
                std::vector<float>* disparities);

// prev_gray, cur_gray, cur_right: CV_8UC1 rectified images of the rig. points/disparities: the
// object's features in the current left image. T_static_prev_cur: the static world's motion
// (T_prevcam_world * T_world_curcam); T_start: the object's motion to refine. other_starts:
// further starts (e.g. the object at rest); the refined motion with the lowest mean grey
// difference over the object's pixels goes on to the static-pixel test.
ObjectAlignResult alignObjectPhotometric(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const cv::Mat& cur_right,
                                         const StereoRig& rig, const std::vector<cv::Point2f>& points,
                                         const std::vector<float>& disparities, const SE3& T_static_prev_cur,
                                         const SE3& T_start, const ObjectAlignOptions& opt = {},
                                         const std::vector<AlignView>& views = {},
                                         const std::vector<SE3>& other_starts = {});

// Whether an alignment holds an object tracked by its pixels alone: it refined, enough samples
// are left, and the static world explains at most two thirds of them. The region (the points'
// box and disparity range) holds floor and background too: on the dev sequences an object
// tracked so keeps 35-90 % of the samples, a region slid onto the background under 30 %.
bool alignmentHoldsObject(const ObjectAlignResult& r, const ObjectAlignOptions& opt = {});

}  // namespace dymslam
