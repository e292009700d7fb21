// Turns a raw StereoCalibration into the rectified StereoRig the pipeline uses
// and rectifies image pairs (undistort + rotate) with precomputed maps.
#pragma once

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

class StereoRectifier {
 public:
  // out_size: size of the rectified images; empty = the calibration's image
  // size. Unrectified input: cv::stereoRectify (alpha 0, CALIB_ZERO_DISPARITY)
  // and fixed-point remap tables. Rectified input: pass-through (or a plain
  // resize when out_size differs). Fails with a message on a broken calibration.
  static Result<StereoRectifier> create(const StereoCalibration& calib, cv::Size out_size = cv::Size());

  const StereoRig& rig() const { return rig_; }
  // True when rectify() passes the images through unchanged.
  bool identity() const { return identity_; }
  cv::Size inputSize() const { return in_size_; }
  cv::Size outputSize() const { return cv::Size(rig_.width, rig_.height); }

  // Rectification rotations (3x3) and new projection matrices (3x4), CV_64F,
  // as cv::stereoRectify defines them (usable with cv::undistortPoints).
  const cv::Mat& leftR() const { return R1_; }
  const cv::Mat& rightR() const { return R2_; }
  const cv::Mat& leftP() const { return P1_; }
  const cv::Mat& rightP() const { return P2_; }

  // Precondition: l and r have inputSize(). Outputs may share data with the
  // inputs when identity().
  void rectify(const cv::Mat& l, const cv::Mat& r, cv::Mat& l_out, cv::Mat& r_out) const;

 private:
  StereoRig rig_;
  bool identity_ = true;
  bool resize_only_ = false;
  cv::Size in_size_;
  cv::Mat R1_, R2_, P1_, P2_;
  cv::Mat map1l_, map2l_, map1r_, map2r_;
};

}  // namespace dymslam
