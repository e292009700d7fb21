// KITTI odometry calib.txt: lines "P0: 12 numbers" .. "P3: ..." (3x4
// row-major rectified projection matrices; optional Tr line ignored). Also
// reads KITTI raw / scene-flow calib_cam_to_cam.txt (P_rect_00..P_rect_03).
#pragma once

#include <string>

#include "dymslam/core/result.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

// gray = false: colour cameras P2 (left) / P3 (right); true: P0 / P1.
// The result is rectified; image size is 0 (calib.txt does not carry it).
// baseline = (P_left[0][3] - P_right[0][3]) / fx.
Result<StereoCalibration> loadKittiCalib(const std::string& path, bool gray);

// Same, from the file's text (`path` only names the source in messages).
Result<StereoCalibration> parseKittiCalib(const std::string& text, const std::string& path, bool gray);

}  // namespace dymslam
