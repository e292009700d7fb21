// Rigid transforms. T_a_b maps coordinates in frame b to frame a.
#pragma once

#include <Eigen/Geometry>

namespace dymslam {

using SE3 = Eigen::Isometry3d;

// Rotation angle (radians) of a rotation matrix, robust near 0 and pi.
double rotationAngle(const Eigen::Matrix3d& R);

// Re-orthonormalises a nearly orthonormal rotation (e.g. parsed from text).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& M);

}  // namespace dymslam
