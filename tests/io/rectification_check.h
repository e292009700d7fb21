// Checks a rectifier against its raw calibration: 3D points projected through
// the distorted cameras (cv::projectPoints), then rectified with the
// rectifier's R/P (cv::undistortPoints), must share a row and have disparity
// bf/Z (Z in the rectified left frame).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "dymslam/io/stereo_rectifier.h"

namespace dymslam::test {

struct RectificationErrors {
  int used = 0;              // points visible in both raw images
  double max_row = 0;        // px
  double max_disparity = 0;  // px, |d - bf/Z|
};

inline RectificationErrors rectificationErrors(const StereoCalibration& c, const StereoRectifier& r) {
  auto K = [](const CameraIntrinsics& ci) {
    return cv::Mat((cv::Mat_<double>(3, 3) << ci.fx, 0, ci.cx, 0, ci.fy, ci.cy, 0, 0, 1));
  };
  const SE3 T_rl = c.T_left_right.inverse();
  cv::Mat R_rl(3, 3, CV_64F), t_rl(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_rl.at<double>(i, j) = T_rl.linear()(i, j);
    t_rl.at<double>(i) = T_rl.translation()(i);
  }
  cv::Mat rvec;
  cv::Rodrigues(R_rl, rvec);
  std::vector<cv::Point3d> pts;
  for (double z : {1.5, 4.0, 12.0})
    for (double x = -0.5; x <= 0.5; x += 0.05)
      for (double y = -0.35; y <= 0.35; y += 0.05) pts.emplace_back(x * z, y * z, z);
  std::vector<cv::Point2d> pl, pr, ql, qr;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K(c.left), c.left.dist, pl);
  cv::projectPoints(pts, rvec, t_rl, K(c.right), c.right.dist, pr);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14);
  cv::undistortPoints(pl, ql, K(c.left), c.left.dist, r.leftR(), r.leftP(), crit);
  cv::undistortPoints(pr, qr, K(c.right), c.right.dist, r.rightR(), r.rightP(), crit);
  RectificationErrors e;
  const double w = c.left.width, h = c.left.height;
  auto inside = [&](cv::Point2d p) { return p.x >= 0 && p.y >= 0 && p.x < w && p.y < h; };
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!inside(pl[i]) || !inside(pr[i])) continue;
    ++e.used;
    const cv::Mat X = (cv::Mat_<double>(3, 1) << pts[i].x, pts[i].y, pts[i].z);
    const double z_rect = cv::Mat(r.leftR() * X).at<double>(2);
    e.max_row = std::max(e.max_row, std::abs(ql[i].y - qr[i].y));
    e.max_disparity = std::max(e.max_disparity, std::abs((ql[i].x - qr[i].x) - r.rig().bf() / z_rect));
  }
  return e;
}

}  // namespace dymslam::test
