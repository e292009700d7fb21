#include "dymslam/io/stereo_rectifier.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "io_test_util.h"
#include "rectification_check.h"

namespace dymslam {
namespace {

using test::contains;

StereoCalibration rectifiedCalib() {
  StereoCalibration c;
  c.left = {640, 480, 500, 500, 319.5, 239.5, {}};
  c.right = c.left;
  c.T_left_right.translation() = Eigen::Vector3d(0.2, 0, 0);
  c.rectified = true;
  return c;
}

StereoCalibration distortedCalib() {
  StereoCalibration c;
  c.left = {640, 480, 480, 482, 322, 236, {-0.25, 0.07, 3e-4, -2e-4, 0}};
  c.right = {640, 480, 485, 484, 316, 244, {-0.24, 0.06, -1e-4, 2e-4, 0}};
  Eigen::Matrix3d R = (Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitZ()))
                          .toRotationMatrix();
  c.T_left_right.linear() = R;
  c.T_left_right.translation() = Eigen::Vector3d(0.12, 0.002, -0.001);
  c.rectified = false;
  return c;
}

TEST(StereoRectifier, RectifiedInputPassesThrough) {
  auto r = StereoRectifier::create(rectifiedCalib());
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->identity());
  EXPECT_EQ(r->rig().width, 640);
  EXPECT_EQ(r->rig().height, 480);
  EXPECT_DOUBLE_EQ(r->rig().fx, 500);
  EXPECT_DOUBLE_EQ(r->rig().cx, 319.5);
  EXPECT_DOUBLE_EQ(r->rig().baseline, 0.2);
  cv::Mat l(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)), rr(480, 640, CV_8UC3, cv::Scalar(4, 5, 6)), lo, ro;
  r->rectify(l, rr, lo, ro);
  EXPECT_EQ(lo.data, l.data);  // no copy, no remap
  EXPECT_EQ(ro.data, rr.data);
}

TEST(StereoRectifier, RectifiedInputResizedScalesIntrinsics) {
  auto r = StereoRectifier::create(rectifiedCalib(), cv::Size(320, 240));
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->identity());
  EXPECT_DOUBLE_EQ(r->rig().fx, 250);
  EXPECT_DOUBLE_EQ(r->rig().cx, 159.5);
  EXPECT_DOUBLE_EQ(r->rig().baseline, 0.2);
  cv::Mat l(480, 640, CV_8UC1, cv::Scalar(7)), lo, ro;
  r->rectify(l, l, lo, ro);
  EXPECT_EQ(lo.size(), cv::Size(320, 240));
}

TEST(StereoRectifier, BrokenCalibrationsAreRejected) {
  struct Case {
    const char* what;
    std::function<void(StereoCalibration&)> breakIt;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"zero focal", [](StereoCalibration& c) { c.left.fx = 0; }, "focal"},
      {"negative focal", [](StereoCalibration& c) { c.right.fy = -3; }, "focal"},
      {"nan cx", [](StereoCalibration& c) { c.left.cx = NAN; }, "principal point"},
      {"zero baseline", [](StereoCalibration& c) { c.T_left_right.translation().setZero(); }, "baseline is zero"},
      {"nan baseline", [](StereoCalibration& c) { c.T_left_right.translation().x() = NAN; }, "non-finite"},
      {"huge baseline", [](StereoCalibration& c) { c.T_left_right.translation().x() = 120; }, "implausible"},
      {"swapped", [](StereoCalibration& c) { c.T_left_right.translation().x() = -0.12; }, "+x"},
      {"not orthonormal", [](StereoCalibration& c) { c.T_left_right.linear()(0, 0) = 1.2; }, "orthonormal"},
      {"reflection", [](StereoCalibration& c) { c.T_left_right.linear().col(2) *= -1; }, "reflection"},
      {"bad dist count", [](StereoCalibration& c) { c.left.dist = {0.1, 0.2, 0.3}; }, "distortion"},
      {"no size", [](StereoCalibration& c) { c.left.width = 0; }, "image size"},
      {"size differs", [](StereoCalibration& c) { c.right.width = 320; }, "sizes differ"},
      {"big rotation", [](StereoCalibration& c) {
         c.T_left_right.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix(); }, "not a stereo pair"},
  };
  for (const auto& k : cases) {
    StereoCalibration c = distortedCalib();
    k.breakIt(c);
    auto r = StereoRectifier::create(c);
    ASSERT_FALSE(r.ok()) << k.what;
    EXPECT_TRUE(contains(r.message(), k.expect)) << k.what << ": " << r.message();
  }
  StereoCalibration c = rectifiedCalib();
  c.left.dist = {0.1, 0, 0, 0};
  c.right.dist = c.left.dist;
  auto r = StereoRectifier::create(c);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.message(), "marked rectified")) << r.message();
}

// After rectification, the projections of a 3D point through the raw
// (distorted, rotated) calibration land on the same row with disparity bf/Z.
TEST(StereoRectifier, RowsAgreeAndDisparityIsBfOverZ) {
  const StereoCalibration c = distortedCalib();
  auto r = StereoRectifier::create(c);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->identity());
  ASSERT_TRUE(r->rig().check().ok());
  EXPECT_NEAR(r->rig().baseline, c.baseline(), 1e-9);
  EXPECT_DOUBLE_EQ(r->rig().cx, r->rightP().at<double>(0, 2));
  const test::RectificationErrors e = test::rectificationErrors(c, *r);
  EXPECT_GT(e.used, 100);
  EXPECT_LT(e.max_row, 0.05);
  EXPECT_LT(e.max_disparity, 0.05);
}

// The remap moves image content to where undistortPoints says it goes.
TEST(StereoRectifier, RemapMovesBlobToRectifiedLocation) {
  const StereoCalibration c = distortedCalib();
  auto r = StereoRectifier::create(c);
  ASSERT_TRUE(r.ok()) << r.message();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.left.fx, 0, c.left.cx, 0, c.left.fy, c.left.cy, 0, 0, 1);
  for (cv::Point2d p : {cv::Point2d(100, 90), cv::Point2d(320, 240), cv::Point2d(560, 400)}) {
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(0));
    cv::circle(img, cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)), 4 * 16, cv::Scalar(255), cv::FILLED,
               cv::LINE_AA, 4);
    cv::Mat lo, ro;
    r->rectify(img, img, lo, ro);
    ASSERT_EQ(lo.size(), cv::Size(r->rig().width, r->rig().height));
    const cv::Moments m = cv::moments(lo, false);
    ASSERT_GT(m.m00, 0);
    const cv::Point2d got(m.m10 / m.m00, m.m01 / m.m00);
    std::vector<cv::Point2d> src{p}, dst;
    cv::undistortPoints(src, dst, K, c.left.dist, r->leftR(), r->leftP());
    EXPECT_LT(cv::norm(got - dst[0]), 0.5) << "blob at " << p << " went to " << got << ", expected " << dst[0];
  }
}

}  // namespace
}  // namespace dymslam
