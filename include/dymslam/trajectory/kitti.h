// KITTI odometry pose format: per line the 12 numbers of the top 3x4 of
// T_world_cam, row-major. Times come from a separate times.txt.
#pragma once

#include <string>
#include <vector>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

// One line without the trailing newline, values as %.9e.
std::string formatKittiLine(const SE3& T);

// Parses 12 numbers (row-major 3x4) starting at v[0]; the rotation is
// re-orthonormalised.
SE3 poseFrom3x4(const double* v);

// Parses KITTI text; `name` is used in error messages as name:line.
Result<std::vector<SE3>> parseKittiPoses(const std::string& text, const std::string& name);

Result<std::vector<SE3>> readKittiPoses(const std::string& path);

// Reads poses and, when times_path is not empty, their times (counts must
// match); without times, t = line index.
Result<Trajectory> readKitti(const std::string& poses_path, const std::string& times_path = "");

// Writes one formatKittiLine per pose, atomically.
Status writeKitti(const std::string& path, const std::vector<SE3>& poses);

}  // namespace dymslam
