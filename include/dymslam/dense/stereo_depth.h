// Dense depth of a rectified stereo pair: OpenCV StereoSGBM (sub-pixel, speckle
// filtered) with an own left-right consistency check; depth = bf / d.
#pragma once

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/dense_params.h"

namespace dymslam {

struct DenseDepth {
  cv::Mat disparity;  // CV_32F, left image, px; 0 = invalid
  cv::Mat depth;      // CV_32F, metres (planar); 0 = invalid
};

// Accuracy of a disparity map against a ground-truth depth map.
struct DisparityAccuracy {
  long gt_pixels = 0;        // pixels with ground truth (depth > 0, inside the search range)
  long estimated = 0;        // of those, pixels with an estimate
  long within_1px = 0;       // of those, |d - d_gt| <= 1
  long within_3px = 0;
  double density() const { return gt_pixels ? double(estimated) / gt_pixels : 0; }
  double share1() const { return estimated ? double(within_1px) / estimated : 0; }
  double share3() const { return estimated ? double(within_3px) / estimated : 0; }
};

class StereoDepth {
 public:
  StereoDepth(const StereoRig& rig, const DenseParams& params);
  ~StereoDepth();
  StereoDepth(const StereoDepth&) = delete;
  StereoDepth& operator=(const StereoDepth&) = delete;

  // left/right: CV_8UC1 or CV_8UC3, same size as the rig.
  Result<DenseDepth> compute(const cv::Mat& left, const cv::Mat& right);

 private:
  struct Impl;
  StereoRig rig_;
  DenseParams params_;
  Impl* impl_;
};

// Compares `disparity` (CV_32F, 0 invalid) with gt_depth_m (CV_32F metres, 0 = none).
// `ignore` (CV_8U, optional): pixels != 0 are not scored. Pixels whose true disparity
// lies outside [0, max_disparity) are not scored.
DisparityAccuracy disparityAccuracy(const cv::Mat& disparity, const cv::Mat& gt_depth_m, double bf,
                                    double max_disparity, const cv::Mat& ignore = cv::Mat());

}  // namespace dymslam
