// ORB-SLAM2/3-style camera settings YAML (OpenCV FileStorage, "%YAML:1.0").
//
// Accepted layouts (first match wins):
//  * ORB-SLAM3 v1: Camera1.fx/fy/cx/cy[/k1 k2 p1 p2 [k3]], Camera.width/height,
//    and either Stereo.b (rectified, metres) or Camera2.* + Stereo.T_c1_c2
//    (opencv-matrix 4x4, maps camera-2 coordinates into camera 1).
//  * ORB-SLAM2: Camera.fx/fy/cx/cy[/k1..k3], Camera.width/height, Camera.bf
//    (fx*baseline) or Camera.b; optionally Camera2.* + Stereo.T_c1_c2 for an
//    unrectified pair.
//  * ORB-SLAM2 explicit rectification: LEFT.K/D/R/P, RIGHT.K/D/R/P,
//    LEFT.width/height (converted to the equivalent extrinsics).
// Camera.type, if present, must be "PinHole". Image size may be absent (the
// calibration then has size 0 and a sequence fills it from the images).
#pragma once

#include <string>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

Result<StereoCalibration> loadOrbSlamSettings(const std::string& path);

// From an opened FileStorage's root; `source` names the file in messages.
// Reports every missing or bad key at once.
Result<StereoCalibration> readOrbSlamSettings(const cv::FileNode& root, const std::string& source);

}  // namespace dymslam
