// Synthetic stereo scene for the mapping tests: a rig like dev_corridor's, a
// forward path that turns, points in front of the cameras, exact projections.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "common/dev_rig.h"

namespace dymslam {
namespace test {


// (u_l, v, u_r) of a camera point; false when behind or outside the image.
inline bool project(const StereoRig& rig, const Eigen::Vector3d& pc, Eigen::Vector3d* z) {
  if (pc.z() < 0.2) return false;
  const double u = rig.fx * pc.x() / pc.z() + rig.cx;
  const double v = rig.fy * pc.y() / pc.z() + rig.cy;
  *z = Eigen::Vector3d(u, v, u - rig.bf() / pc.z());
  return u >= 0 && u < rig.width && v >= 0 && v < rig.height && (*z)[2] >= 0;
}

inline SE3 axisAngle(double angle, const Eigen::Vector3d& axis) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return T;
}

// T_world_kf of keyframe i: 0.25 m steps forward (z), turning 2 deg per keyframe about y.
inline SE3 pathPose(int i) {
  SE3 T = axisAngle(0.035 * i, Eigen::Vector3d::UnitY());
  T.translation() = Eigen::Vector3d(0.05 * i * i * 0.1, 0.01 * i, 0.25 * i);
  return T;
}

// `n` points seen by keyframe `ref` of the path, depth in [min_depth, max_depth] m.
inline std::vector<Eigen::Vector3d> scenePoints(const StereoRig& rig, int n, int ref, std::mt19937* rng,
                                                double min_depth = 1.5, double max_depth = 10.0) {
  std::uniform_real_distribution<double> u(30, rig.width - 30), v(30, rig.height - 30), d(min_depth, max_depth);
  std::vector<Eigen::Vector3d> out;
  const SE3 T = pathPose(ref);
  for (int i = 0; i < n; ++i) {
    const double z = d(*rng);
    Eigen::Vector3d pc((u(*rng) - rig.cx) * z / rig.fx, (v(*rng) - rig.cy) * z / rig.fy, z);
    out.push_back(T * pc);
  }
  return out;
}

// A pose perturbed by `trans` metres and `rot_deg` degrees in random directions.
inline SE3 perturb(const SE3& T, double trans, double rot_deg, std::mt19937* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d a(g(*rng), g(*rng), g(*rng)), b(g(*rng), g(*rng), g(*rng));
  SE3 d = axisAngle(rot_deg * M_PI / 180.0, a);
  d.translation() = trans * b.normalized();
  return T * d;
}

}  // namespace test
}  // namespace dymslam
