#include "dymslam/io/stereo_rectifier.h"

#include <cmath>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dymslam {
namespace {

cv::Mat cameraMatrix(const CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

cv::Mat distCoeffs(const CameraIntrinsics& c) {
  cv::Mat d(1, static_cast<int>(c.dist.size()), CV_64F);
  for (size_t i = 0; i < c.dist.size(); ++i) d.at<double>(0, static_cast<int>(i)) = c.dist[i];
  return c.dist.empty() ? cv::Mat() : d;
}

Error fail(const std::string& msg) { return Error{"stereo rectification: " + msg}; }

}  // namespace

Result<StereoRectifier> StereoRectifier::create(const StereoCalibration& calib, cv::Size out_size) {
  if (Status s = calib.check(true); !s) return Error{s.message()};
  if (out_size.width < 0 || out_size.height < 0) return fail("negative output size");
  const cv::Size in_size(calib.left.width, calib.left.height);
  if (out_size.empty()) out_size = in_size;

  StereoRectifier r;
  r.in_size_ = in_size;
  r.rig_.width = out_size.width;
  r.rig_.height = out_size.height;

  if (calib.rectified) {
    // Scale about pixel centres (OpenCV convention: centres at integers).
    const double sx = double(out_size.width) / in_size.width;
    const double sy = double(out_size.height) / in_size.height;
    r.rig_.fx = calib.left.fx * sx;
    r.rig_.fy = calib.left.fy * sy;
    r.rig_.cx = (calib.left.cx + 0.5) * sx - 0.5;
    r.rig_.cy = (calib.left.cy + 0.5) * sy - 0.5;
    r.rig_.baseline = calib.T_left_right.translation().x();
    r.identity_ = (out_size == in_size);
    r.resize_only_ = !r.identity_;
    r.R1_ = cv::Mat::eye(3, 3, CV_64F);
    r.R2_ = cv::Mat::eye(3, 3, CV_64F);
    r.P1_ = (cv::Mat_<double>(3, 4) << r.rig_.fx, 0, r.rig_.cx, 0, 0, r.rig_.fy, r.rig_.cy, 0, 0, 0, 1, 0);
    r.P2_ = r.P1_.clone();
    r.P2_.at<double>(0, 3) = -r.rig_.bf();
  } else {
    // OpenCV wants the transform taking left-camera coordinates to the right camera.
    const SE3 T_right_left = calib.T_left_right.inverse();
    cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R.at<double>(i, j) = T_right_left.linear()(i, j);
      T.at<double>(i) = T_right_left.translation()(i);
    }
    cv::Mat Q;
    const cv::Mat K1 = cameraMatrix(calib.left), K2 = cameraMatrix(calib.right);
    const cv::Mat D1 = distCoeffs(calib.left), D2 = distCoeffs(calib.right);
    try {
      cv::stereoRectify(K1, D1, K2, D2, in_size, R, T, r.R1_, r.R2_, r.P1_, r.P2_, Q,
                        cv::CALIB_ZERO_DISPARITY, 0.0, out_size);
    } catch (const cv::Exception& e) {
      return fail(std::string("cv::stereoRectify failed: ") + e.what());
    }
    const double f = r.P1_.at<double>(0, 0);
    r.rig_.fx = f;
    r.rig_.fy = r.P1_.at<double>(1, 1);
    r.rig_.cx = r.P1_.at<double>(0, 2);
    r.rig_.cy = r.P1_.at<double>(1, 2);
    r.rig_.baseline = (f > 0) ? -r.P2_.at<double>(0, 3) / f : 0.0;
    if (std::abs(r.P2_.at<double>(1, 3)) > 1e-9 * std::abs(r.P2_.at<double>(0, 3)))
      return fail("the rectified pair is vertical; expected a horizontal stereo pair");
    if (std::abs(r.P2_.at<double>(0, 2) - r.rig_.cx) > 1e-6)
      return fail("rectified principal points differ; CALIB_ZERO_DISPARITY not honoured");
    if (Status s = r.rig_.check(); !s)
      return fail(s.message() + " (alpha 0 found no valid common image area; is the calibration for this resolution?)");
    try {
      cv::initUndistortRectifyMap(K1, D1, r.R1_, r.P1_, out_size, CV_16SC2, r.map1l_, r.map2l_);
      cv::initUndistortRectifyMap(K2, D2, r.R2_, r.P2_, out_size, CV_16SC2, r.map1r_, r.map2r_);
    } catch (const cv::Exception& e) {
      return fail(std::string("cv::initUndistortRectifyMap failed: ") + e.what());
    }
    r.identity_ = false;
  }
  if (Status s = r.rig_.check(); !s) return fail(s.message());
  return r;
}

void StereoRectifier::rectify(const cv::Mat& l, const cv::Mat& r, cv::Mat& l_out, cv::Mat& r_out) const {
  if (identity_) {
    l_out = l;
    r_out = r;
    return;
  }
  const cv::Size out = outputSize();
  if (resize_only_) {
    cv::resize(l, l_out, out, 0, 0, cv::INTER_AREA);
    cv::resize(r, r_out, out, 0, 0, cv::INTER_AREA);
    return;
  }
  // remap cannot work in place; use temporaries when outputs alias inputs.
  cv::Mat lo, ro;
  cv::remap(l, lo, map1l_, map2l_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(r, ro, map1r_, map2r_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  l_out = lo;
  r_out = ro;
}

}  // namespace dymslam
