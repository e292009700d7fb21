// Direct image alignment: the rigid motion that best maps the pixels of one image (with depth)
// onto another by their grey levels. Used for the object poses (segmentation) and the dense
// motion check.
#pragma once

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam {

// Grey image for the alignment and the motion check (CV_32F, lightly smoothed) from a BGR or grey image.
cv::Mat motionCheckImage(const cv::Mat& image);

struct PhotometricRefineOptions {
  int stride = 2;             // every n-th pixel of the mask in x and y
  int iterations = 8;         // Gauss-Newton steps per level
  double coarse_sigma = 2.5;  // first a level blurred this much (px, 0: none), then the images as given
  double huber = 10.0;        // grey levels
  double max_shift_px = 4.0;  // the refined motion may move the pixels this far (mean) from where
                              // the start put them; else the start is kept
  int min_pixels = 50;
};

// Refines a motion T_prev_cur (current camera frame -> earlier camera frame) by direct image
// alignment of the pixels in `mask` (CV_8U) with depth: Gauss-Newton on the Huber-weighted
// grey-level differences I_prev(pi(T p)) - I_cur(u), coarse level first. Returns the start when
// too few pixels, when the result does not lower the mean difference, or when it moved the
// pixels too far.
SE3 refineMotionPhotometric(const cv::Mat& grey_cur, const cv::Mat& depth, const cv::Mat& grey_prev,
                            const StereoRig& rig, const cv::Mat& mask, const SE3& T_start,
                            const PhotometricRefineOptions& opt = {});

// Mean |I_prev(pi(T p)) - I_cur(u)| over the pixels of `mask` with depth (every stride-th in x
// and y) that land in grey_prev under T (same images as refineMotionPhotometric); n: how many
// landed. 0 when none did.
double photometricCost(const cv::Mat& grey_cur, const cv::Mat& depth, const cv::Mat& grey_prev, const StereoRig& rig,
                       const cv::Mat& mask, const SE3& T, int stride, int* n);

// Disparity (px, CV_32F, region-sized, 0 = none) of the left pixels in `region` within [lo, hi],
// by semi-global matching (block size `block`) of the image rows the region covers; left and
// right: CV_8UC1 rectified images.
cv::Mat regionDisparity(const cv::Mat& left, const cv::Mat& right, cv::Rect region, double lo, double hi, int block);

// Bilinear sample of a CV_32F image; false outside [0, W-1) x [0, H-1).
bool sampleBilinear(const cv::Mat& img, float u, float v, float* out);

}  // namespace dymslam
