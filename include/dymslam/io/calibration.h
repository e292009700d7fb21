// Raw (possibly distorted, unrectified) stereo calibration as read from a
// dataset or camera settings file; StereoRectifier turns it into a StereoRig.
#pragma once

#include <string>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"

namespace dymslam {

// Pinhole camera with OpenCV radial-tangential distortion.
struct CameraIntrinsics {
  int width = 0;   // pixels; 0 = unknown (e.g. KITTI calib.txt; filled from the images)
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> dist;  // k1 k2 p1 p2 [k3] (OpenCV order); empty = no distortion

  bool hasDistortion() const;
  // Names the first bad value; `who` prefixes the message (e.g. "left camera").
  Status check(const std::string& who, bool require_size = true) const;
};

struct StereoCalibration {
  CameraIntrinsics left, right;
  SE3 T_left_right = SE3::Identity();  // maps right-camera coordinates into left-camera coordinates
  bool rectified = false;  // true: identical undistorted intrinsics, parallel axes, x-only baseline

  double baseline() const { return T_left_right.translation().norm(); }
  // Checks intrinsics, that the rotation is orthonormal, that the baseline is
  // positive/finite/plausible and that the right camera lies at +x of the left
  // one; for rectified calibrations also that the pair really is rectified.
  Status check(bool require_size = true) const;
};

// Applies a known image size to both cameras (used when the calibration file
// does not carry one); keeps an existing, different size as is.
void fillImageSize(StereoCalibration& calib, int width, int height);

}  // namespace dymslam
