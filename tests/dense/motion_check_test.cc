#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "common/dev_rig.h"
#include "dymslam/dense/motion_check.h"

namespace dymslam {
namespace {

// A 200 x 100 px camera (f = 100 px) looking at a textured plane 2 m away. An object
// (the 60x40 px square at x in [60, 120), y in [30, 70)) moved 4 px to the right between the
// earlier frame and this one; the camera stood still. Superpixels: a grid of 10x10 px cells.
struct Scene {
  StereoRig rig = test::centredRig(200, 100, 100, 0.1);
  cv::Mat prev, cur, depth;
  Superpixels sp;
  std::vector<MotionModelWarp> models;
  static bool inObject(int cx, int cy) { return cx >= 6 && cx < 12 && cy >= 3 && cy < 7; }
  int cell(int cx, int cy) const { return cy * 20 + cx; }

  explicit Scene(bool textured = true) {
    cv::Mat tex(100, 200, CV_8U);
    cv::RNG rng(7);
    rng.fill(tex, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(tex, tex, cv::Size(5, 5), 1.2);
    if (!textured) tex.setTo(128);
    prev = tex.clone();
    cur = tex.clone();
    for (int y = 30; y < 70; ++y)
      for (int x = 60; x < 120; ++x) cur.at<std::uint8_t>(y, x) = tex.at<std::uint8_t>(y, x - 4);
    depth = cv::Mat(100, 200, CV_32F, cv::Scalar(2.0f));
    sp.labels = cv::Mat(100, 200, CV_32S);
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 200; ++x) sp.labels.at<int>(y, x) = cell(x / 10, y / 10);
    sp.sp.resize(200);
    for (int cy = 0; cy < 10; ++cy)
      for (int cx = 0; cx < 20; ++cx) {
        Superpixel& s = sp.sp[cell(cx, cy)];
        s.x = 10 * cx + 4.5f;
        s.y = 10 * cy + 4.5f;
        s.count = s.depth_count = 100;
        s.inv_depth = 0.5f;
      }
    // Static: the camera stood still. Object: 4 px at 2 m = 0.08 m to the right since then.
    MotionModelWarp object;
    object.label = 1;
    object.T_prev_cur = SE3(Eigen::Translation3d(-0.08, 0, 0));
    models = {MotionModelWarp{}, object};
  }
  std::vector<std::vector<float>> costs(const MotionCheckOptions& opt = {}) const {
    return superpixelWarpCosts(sp, motionCheckImage(cur), depth, motionCheckImage(prev), rig, models, opt);
  }
};

TEST(MotionCheck, EachModelFitsItsOwnPixels) {
  const Scene s;
  const auto c = s.costs();
  ASSERT_EQ(c.size(), 200u);
  const int obj = s.cell(8, 4), bg = s.cell(2, 2);
  EXPECT_LT(c[obj][1], 1.0f);          // the object's motion explains its pixels
  EXPECT_GT(c[obj][0], 8.0f);          // the static one does not
  EXPECT_LT(c[bg][0], 1.0f);
  EXPECT_GT(c[bg][1], 8.0f);
}

TEST(MotionCheck, PixelsWithoutDepthOrOffTheEarlierImageAreNotJudged) {
  Scene s;
  s.depth(cv::Rect(0, 0, 10, 10)).setTo(0);  // cell (0, 0): no depth
  const auto c = s.costs();
  EXPECT_EQ(c[s.cell(0, 0)][0], -1.0f);
  EXPECT_EQ(c[s.cell(0, 0)][1], -1.0f);
  // Cell (0, 5) under the object's motion lands 4 px further left: 6 of its 10 columns stay
  // inside the earlier image (60 samples), under the static motion all 100 do.
  MotionCheckOptions opt;
  opt.stride = 1;
  opt.min_pixels = 70;
  const auto c2 = s.costs(opt);
  EXPECT_GE(c2[s.cell(0, 5)][0], 0.0f);
  EXPECT_EQ(c2[s.cell(0, 5)][1], -1.0f);
  opt.min_pixels = 60;
  EXPECT_GE(s.costs(opt)[s.cell(0, 5)][1], 0.0f);
}

TEST(MotionCheck, RelabelsTheObjectsUnlabelledPartsAndTheSpillBack) {
  Scene s;
  std::vector<int> labels(200, 0);
  labels[s.cell(8, 4)] = 1;   // the one superpixel the features gave the object
  labels[s.cell(13, 4)] = 1;  // spill onto the static wall next to it
  const auto c = s.costs();
  EXPECT_EQ(relabelByMotion(s.sp, c, s.models, {}, &labels), 4 * 6 - 1 + 1);
  for (int cy = 0; cy < 10; ++cy)
    for (int cx = 0; cx < 20; ++cx)
      EXPECT_EQ(labels[s.cell(cx, cy)], Scene::inObject(cx, cy) ? 1 : 0) << cx << "," << cy;
}

TEST(MotionCheck, TheRegionBoundsWhereAnObjectTakesSuperpixels) {
  Scene s;
  s.models[1].region = cv::Rect(60, 30, 30, 40);  // only the left half of the object
  std::vector<int> labels(200, 0);
  const auto c = s.costs();
  relabelByMotion(s.sp, c, s.models, {}, &labels);
  for (int cy = 3; cy < 7; ++cy)
    for (int cx = 6; cx < 12; ++cx) EXPECT_EQ(labels[s.cell(cx, cy)], cx < 9 ? 1 : 0) << cx << "," << cy;
}

TEST(MotionCheck, TexturelessSuperpixelsKeepTheirLabels) {
  Scene s(/*textured=*/false);
  std::vector<int> labels(200, 0);
  labels[s.cell(8, 4)] = 1;
  const std::vector<int> before = labels;
  EXPECT_EQ(relabelByMotion(s.sp, s.costs(), s.models, {}, &labels), 0);
  EXPECT_EQ(labels, before);
}

TEST(MotionCheck, LabelsWithoutAModelAreKept) {
  Scene s;
  std::vector<int> labels(200, 0);
  labels[s.cell(2, 2)] = 7;  // an object with no pose in the earlier frame
  relabelByMotion(s.sp, s.costs(), s.models, {}, &labels);
  EXPECT_EQ(labels[s.cell(2, 2)], 7);
}

}  // namespace
}  // namespace dymslam

namespace dymslam {
namespace {

TEST(MotionCheck, PhotometricRefinementRecoversTheObjectsMotion) {
  const Scene s;
  cv::Mat mask(100, 200, CV_8U, cv::Scalar(0));
  mask(cv::Rect(62, 32, 56, 36)).setTo(255);
  SE3 start = SE3(Eigen::Translation3d(-0.05, 0.02, 0.0));  // 1.5 px and 1 px off
  const SE3 T = refineMotionPhotometric(motionCheckImage(s.cur), s.depth, motionCheckImage(s.prev), s.rig, mask, start);
  EXPECT_NEAR(T.translation().x(), -0.08, 0.005);
  EXPECT_NEAR(T.translation().y(), 0.0, 0.005);
  EXPECT_LT(rotationAngle(T.linear()) * 180 / M_PI, 0.5);
}

}  // namespace
}  // namespace dymslam
