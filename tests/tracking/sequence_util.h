// Test helpers: load a dev_* sequence (KITTI-like layout) and score a trajectory.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "common/dev_rig.h"

namespace dymslam::test {

inline std::string framePath(const std::string& dir, const char* cam, int i) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "/%s/%06d.jpg", cam, i);
  return dir + buf;
}

// Frame i of a dev_* sequence (colour left and right images) as the tracker takes it.
inline StereoFrame loadStereoFrame(const std::string& dir, int i) {
  StereoFrame f;
  f.index = i;
  f.left = cv::imread(framePath(dir, "image_2", i), cv::IMREAD_COLOR);
  f.right = cv::imread(framePath(dir, "image_3", i), cv::IMREAD_COLOR);
  return f;
}

// The next 12 numbers of `ss` as a 3x4 [R | t] (R made a rotation); false when they are not there.
inline bool readPose34(std::istringstream& ss, SE3* T) {
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) ss >> m(r, c);
  if (!ss) return false;
  *T = SE3::Identity();
  T->linear() = nearestRotation(m.leftCols<3>());
  T->translation() = m.col(3);
  return true;
}

inline bool loadPoses(const std::string& path, std::vector<SE3>* poses) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    SE3 T;
    if (readPose34(ss, &T)) poses->push_back(T);
  }
  return true;
}

// objects.txt of a dev sequence: frame id <12 numbers of T_world_object> visible_pixels, as
// frame -> id -> T_world_object.
inline std::map<int, std::map<int, SE3>> loadObjectPoses(const std::string& path) {
  std::map<int, std::map<int, SE3>> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    int f, id;
    ss >> f >> id;
    SE3 T;
    if (readPose34(ss, &T)) out[f][id] = T;
  }
  return out;
}

struct TrajectoryErrors {
  double ate_rmse_m = 0;       // after SE(3) alignment
  double rot_rmse_deg = 0;     // after the same alignment
  double rpe_rot_rmse_deg = 0; // frame-to-frame rotation error
  double rpe_trans_rmse_m = 0; // frame-to-frame translation error
  double ate_unaligned_m = 0;  // no alignment (both trajectories start at the identity)
  double rot_unaligned_deg = 0;
  double path_length_m = 0;
};

inline TrajectoryErrors scoreTrajectory(const std::vector<SE3>& est, const std::vector<SE3>& gt) {
  TrajectoryErrors e;
  const std::size_t n = std::min(est.size(), gt.size());
  if (n < 2) return e;
  Eigen::Matrix3Xd a(3, n), b(3, n);
  for (std::size_t i = 0; i < n; ++i) {
    a.col(i) = est[i].translation();
    b.col(i) = gt[i].translation();
  }
  const Eigen::Matrix4d M = Eigen::umeyama(a, b, false);
  SE3 A = SE3::Identity();
  A.linear() = M.topLeftCorner<3, 3>();
  A.translation() = M.topRightCorner<3, 1>();
  double se = 0, sr = 0, srr = 0, srt = 0, seu = 0, sru = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const SE3 Ti = A * est[i];
    se += (Ti.translation() - gt[i].translation()).squaredNorm();
    const double ang = rotationAngle(gt[i].linear().transpose() * Ti.linear()) * 180.0 / M_PI;
    sr += ang * ang;
    seu += (est[i].translation() - gt[i].translation()).squaredNorm();
    const double angu = rotationAngle(gt[i].linear().transpose() * est[i].linear()) * 180.0 / M_PI;
    sru += angu * angu;
    if (i > 0) {
      const SE3 de = est[i - 1].inverse() * est[i];
      const SE3 dg = gt[i - 1].inverse() * gt[i];
      const SE3 d = dg.inverse() * de;
      const double ra = rotationAngle(d.linear()) * 180.0 / M_PI;
      srr += ra * ra;
      srt += d.translation().squaredNorm();
      e.path_length_m += (gt[i].translation() - gt[i - 1].translation()).norm();
    }
  }
  e.ate_rmse_m = std::sqrt(se / n);
  e.rot_rmse_deg = std::sqrt(sr / n);
  e.ate_unaligned_m = std::sqrt(seu / n);
  e.rot_unaligned_deg = std::sqrt(sru / n);
  e.rpe_rot_rmse_deg = std::sqrt(srr / (n - 1));
  e.rpe_trans_rmse_m = std::sqrt(srt / (n - 1));
  return e;
}

// Stress test: blackens the static background whose world point (ground-truth depth and
// pose) lies right of the world x = x_keep plane (left image, and the same surface in the
// right image), so that the moving objects carry a larger share of the features. The cut
// is fixed in the world, so it moves like the static scene.
inline void blackenBackground(const std::string& dir, int i, double x_keep, const SE3& T_wc, StereoFrame* f) {
  char name[64];
  std::snprintf(name, sizeof(name), "/masks/%06d.png", i);
  const cv::Mat mask = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
  std::snprintf(name, sizeof(name), "/depth/%06d.png", i);
  const cv::Mat depth = cv::imread(dir + name, cv::IMREAD_UNCHANGED);
  if (mask.empty() || depth.empty()) return;
  const double bf = devRig().bf();
  const StereoRig rig = devRig();
  cv::Mat right_keep(f->right.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int m = mask.at<std::uint8_t>(y, x);
      const double z = depth.at<std::uint16_t>(y, x) / 1000.0;
      const Eigen::Vector3d pc((x - rig.cx) * z / rig.fx, (y - rig.cy) * z / rig.fy, z);
      const bool keep_px = (m != 0 && m != 255) || (z > 0 && (T_wc * pc).x() < x_keep);
      if (keep_px && z > 0) {
        const int xr = static_cast<int>(std::lround(x - bf / z));
        for (int dx = -1; dx <= 1; ++dx)
          if (xr + dx >= 0 && xr + dx < mask.cols) right_keep.at<std::uint8_t>(y, xr + dx) = 1;
      }
      if (!keep_px) f->left.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
    }
  f->right.setTo(cv::Scalar(0, 0, 0), right_keep == 0);
}

}  // namespace dymslam::test
