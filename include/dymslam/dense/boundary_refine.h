// Pixel-level refinement of object outlines by motion. Superpixels follow colour and depth
// edges, but one that straddles an object's outline (the floor it stands on, a background
// strip the left camera sees and the right one does not) carries a single label. Here each
// pixel near an object's outline is moved into an earlier frame under the static world's motion
// and under the object's, and a small patch around it is compared with that frame. The log
// ratio of the two costs is the pixel's evidence for the object; one pixel's evidence is noisy
// (image noise, a patch that changes shape as the object turns), so it is averaged over the
// pixels around it of like colour and depth (the adaptive support weights of local stereo) and
// a clear mean moves the pixel to the object or to the static world.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/motion_check.h"

namespace dymslam {

struct BoundaryRefineOptions {
  int band_px = 12;             // pixels within this distance of an object's outline (either side) are judged
  int patch_radius = 2;         // (2r+1)^2 patch per pixel (at most 5); its mean difference is taken
                                // out (a shadow moving with an object darkens the floor, its texture stays)
  float truncate = 30.0f;       // per-sample |grey difference| cap
  double max_cost = 5.0;        // a pixel that neither motion explains this well (mean grey levels) has no say
  double min_flow_px = 1.0;     // ... nor one the two motions move less than this apart
  int support_radius = 12;      // window of the average (px; sampled every 2nd px from 4 up)
  double sigma_colour = 20.0;   // weight exp(-|dBGR|^2 / 2 s_c^2 - |d(1/z)|^2 / 2 s_d^2 - r^2 / 2 (R/1.5)^2)
  double sigma_inv_depth = 0.05;
  double min_evidence = 0.25;   // |mean log ratio| that moves a pixel (each ratio clipped to +-2)
  int fill_search_px = 24;      // pixels without depth take the farther depth of the nearest valid
                                // pixels left and right on their row, within this distance
};

// Left-occlusion fill for the test: each pixel of `depth` (CV_32F m, 0 = none) inside `roi`
// without depth takes the larger of the nearest valid depths to its left and right on its row
// within `search` px (or the one found; stays 0 when none). Returns a copy of the roi.
cv::Mat fillDepthFromBackground(const cv::Mat& depth, const cv::Rect& roi, int search);

// Mean distance (px) between where two motions (current camera -> earlier camera) take the
// pixels of `mask` (CV_8U) with depth, every `stride`-th in x and y; 0 when none.
double meanMotionApart(const cv::Mat& mask, const cv::Mat& depth, const StereoRig& rig, const SE3& a, const SE3& b,
                       int stride = 4);

// One earlier frame the outline is checked against.
struct OutlineView {
  cv::Mat grey_prev;               // its motionCheckImage
  SE3 T_static = SE3::Identity();  // current camera frame -> that camera frame, for the static world
  SE3 T_object = SE3::Identity();  // ... and for the object
};

// Refines object `label`'s outline in `labels` (CV_32S): the pixels within band_px of it
// move to the object or to the static world by the evidence of the views (summed over
// them). Pixels of other objects are never touched. bgr: CV_8UC3 (or CV_8UC1) image; grey_cur
// its motionCheckImage; depth: CV_32F m (0 = none). Returns the number of pixels changed.
int refineOutlineByMotion(const cv::Mat& bgr, const cv::Mat& grey_cur, const cv::Mat& depth, const StereoRig& rig,
                          int label, const std::vector<OutlineView>& views, const BoundaryRefineOptions& opt,
                          cv::Mat* labels);

}  // namespace dymslam
