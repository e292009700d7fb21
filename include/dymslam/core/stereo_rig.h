// The rectified stereo rig every stage works with, and the frame type that
// enters the pipeline.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"

namespace dymslam {

// A rectified, undistorted stereo pair: identical pinhole intrinsics, the right
// camera displaced by +baseline along the left camera's x axis. A left pixel
// (u, v) with depth Z is seen at (u - bf/Z, v) in the right image.
struct StereoRig {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline = 0;  // metres

  double bf() const { return fx * baseline; }
  // Depth noise of a point at depth z whose disparity has this noise (px): z^2 / bf * sigma.
  double depthSigma(double z, double sigma_disparity_px) const { return z * z / std::max(1e-9, bf()) * sigma_disparity_px; }
  // Checks that the values describe a usable rig; names the first bad value.
  Status check() const;
};

// One rectified stereo pair at one instant.
struct StereoFrame {
  std::uint64_t index = 0;  // input frame number (0-based, counts skipped frames)
  double timestamp = 0;     // seconds
  cv::Mat left;             // CV_8UC3 (BGR) or CV_8UC1
  cv::Mat right;            // same size and type as left
};

}  // namespace dymslam
