// Synthetic keyframes for the map tests.
#pragma once

#include <opencv2/core.hpp>

#include "common/dev_rig.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam::test {

inline StereoRig smallRig() { return centredRig(160, 120, 120, 0.12); }

inline cv::Mat constDepth(const StereoRig& rig, float z) { return cv::Mat(rig.height, rig.width, CV_32F, cv::Scalar(z)); }

inline cv::Mat colourImage(const StereoRig& rig) {
  cv::Mat bgr(rig.height, rig.width, CV_8UC3);
  for (int y = 0; y < rig.height; ++y)
    for (int x = 0; x < rig.width; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, 100);
  return bgr;
}

}  // namespace dymslam::test
