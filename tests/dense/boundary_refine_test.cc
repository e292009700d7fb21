#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "common/dev_rig.h"
#include "dymslam/dense/boundary_refine.h"

namespace dymslam {
namespace {

// A 200 x 100 px camera (f = 100 px) looking at a textured plane 2 m away; the camera stood
// still. An object, the 60 x 40 px square x in [60, 120), y in [30, 70) with its own texture,
// moved 4 px to the right since the earlier frame (0.08 m at 2 m).
struct Scene {
  StereoRig rig = test::centredRig(200, 100, 100, 0.1);
  cv::Mat prev_bgr, cur_bgr, depth;
  std::vector<OutlineView> views;
  static bool inObject(int x, int y) { return x >= 60 && x < 120 && y >= 30 && y < 70; }

  // lit: the floor below the object (y >= 70) is 20 grey levels brighter now (shading that
  // changes as the camera moves).
  explicit Scene(bool lit = false) {
    cv::Mat bg(100, 200, CV_8U), obj(100, 200, CV_8U);
    cv::RNG rng(11);
    rng.fill(bg, cv::RNG::UNIFORM, 0, 255);
    rng.fill(obj, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(bg, bg, cv::Size(5, 5), 1.2);
    cv::GaussianBlur(obj, obj, cv::Size(5, 5), 1.2);
    bg = bg / 2 + 64;  // room for the light
    auto render = [&](int shift, int light) {
      cv::Mat im = bg.clone();
      for (int y = 0; y < 100; ++y)
        for (int x = 0; x < 200; ++x) {
          const int xo = x - shift;  // where the point was before the move
          if (inObject(xo, y))
            im.at<std::uint8_t>(y, x) = obj.at<std::uint8_t>(y, xo);
          else if (y >= 70)
            im.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(im.at<std::uint8_t>(y, x) + light);
        }
      cv::Mat bgr;
      cv::cvtColor(im, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    };
    prev_bgr = render(0, 0);
    cur_bgr = render(4, lit ? 20 : 0);
    depth = cv::Mat(100, 200, CV_32F, cv::Scalar(2.0f));
    OutlineView v;
    v.grey_prev = motionCheckImage(prev_bgr);
    v.T_object = SE3(Eigen::Translation3d(-0.08, 0, 0));
    views = {v};
  }
  // The object's true region in this frame.
  static bool truth(int x, int y) { return inObject(x - 4, y); }
  // Labels: the true region grown by `grow` px on the left and bottom and cut by `cut` px on
  // the right (a superpixel outline that spilled onto the floor and missed a strip).
  static cv::Mat labels(int grow, int cut) {
    cv::Mat l(100, 200, CV_32S, cv::Scalar(0));
    for (int y = 30; y < 70 + grow; ++y)
      for (int x = 64 - grow; x < 124 - cut; ++x) l.at<int>(y, x) = 1;
    return l;
  }
  int refine(cv::Mat* l, const BoundaryRefineOptions& opt = {}) const {
    return refineOutlineByMotion(cur_bgr, motionCheckImage(cur_bgr), depth, rig, 1, views, opt, l);
  }
};

// Pixels where the labels and the truth disagree.
int errors(const cv::Mat& l) {
  int e = 0;
  for (int y = 0; y < l.rows; ++y)
    for (int x = 0; x < l.cols; ++x) e += (l.at<int>(y, x) == 1) != Scene::truth(x, y);
  return e;
}

TEST(BoundaryRefine, OutlineMovesToWhereTheMotionsChange) {
  const Scene s;
  cv::Mat l = Scene::labels(6, 5);
  const int before = errors(l);
  ASSERT_GT(before, 500);
  EXPECT_GT(s.refine(&l), 400);
  // What is left: the 4 px strip the object uncovered since the earlier frame (no motion
  // explains it) and a pixel or two where the support window straddles the outline.
  EXPECT_LT(errors(l), before * 2 / 5) << "before: " << before;
  int spill = 0;  // the floor 2-6 px below the object
  for (int y = 72; y < 76; ++y)
    for (int x = 58; x < 124; ++x) spill += l.at<int>(y, x) == 1;
  EXPECT_LT(spill, 20);
  int missed = 0;  // the cut strip on the right, 3 px in
  for (int y = 34; y < 66; ++y) missed += l.at<int>(y, 120) != 1;
  EXPECT_LT(missed, 4);
}

TEST(BoundaryRefine, ACorrectOutlineStays) {
  const Scene s;
  cv::Mat l = Scene::labels(0, 0);
  s.refine(&l);
  EXPECT_LT(errors(l), 150);
}

TEST(BoundaryRefine, SpillOntoAFloorThatGotBrighterIsRemoved) {
  // The patch costs take out their mean difference: the floor's texture still matches.
  const Scene s(/*lit=*/true);
  cv::Mat l = Scene::labels(6, 0);
  s.refine(&l);
  int spill = 0;
  for (int y = 71; y < 76; ++y)
    for (int x = 64; x < 124; ++x) spill += l.at<int>(y, x) == 1;
  EXPECT_LT(spill, 30) << "of 300";
}

TEST(BoundaryRefine, NoMotionNoChange) {
  Scene s;
  s.views[0].T_object = SE3::Identity();  // the object stood still: nothing tells them apart
  cv::Mat l = Scene::labels(6, 5);
  const cv::Mat before = l.clone();
  EXPECT_EQ(s.refine(&l), 0);
  EXPECT_EQ(cv::countNonZero(l != before), 0);
}

TEST(BoundaryRefine, OtherObjectsArePassedOver) {
  const Scene s;
  cv::Mat l = Scene::labels(6, 5);
  l(cv::Rect(50, 30, 10, 40)).setTo(2);  // a second object over part of the spill
  s.refine(&l);
  EXPECT_EQ(cv::countNonZero(l(cv::Rect(50, 30, 10, 40)) != 2), 0);
}

TEST(BoundaryRefine, OcclusionFillTakesTheFartherSide) {
  cv::Mat d(1, 10, CV_32F, cv::Scalar(0));
  d.at<float>(0, 1) = 2.0f;  // object
  d.at<float>(0, 6) = 5.0f;  // background
  const cv::Mat f = fillDepthFromBackground(d, cv::Rect(0, 0, 10, 1), 4);
  EXPECT_FLOAT_EQ(f.at<float>(0, 3), 5.0f);   // both found: the farther
  EXPECT_FLOAT_EQ(f.at<float>(0, 0), 2.0f);   // only one side found
  EXPECT_FLOAT_EQ(f.at<float>(0, 9), 5.0f);
  EXPECT_FLOAT_EQ(f.at<float>(0, 1), 2.0f);   // valid depths kept
  const cv::Mat g = fillDepthFromBackground(d, cv::Rect(0, 0, 10, 1), 1);
  EXPECT_FLOAT_EQ(g.at<float>(0, 4), 0.0f);   // nothing within reach
}

TEST(BoundaryRefine, EvidenceAddsUpOverViews) {
  const Scene s;
  cv::Mat one = Scene::labels(6, 5), two = one.clone();
  s.refine(&one);
  // A second earlier frame in which the object had not moved yet says nothing ...
  Scene still = s;
  OutlineView idle = s.views[0];
  idle.T_object = idle.T_static;
  still.views.push_back(idle);
  still.refine(&two);
  EXPECT_EQ(cv::countNonZero(one != two), 0);
  // ... and one that contradicts the first cancels it: nothing moves.
  Scene split = s;
  OutlineView wrong = s.views[0];
  std::swap(wrong.T_object, wrong.T_static);
  split.views.push_back(wrong);
  cv::Mat l = Scene::labels(6, 5);
  EXPECT_LT(split.refine(&l), 100);
}

TEST(BoundaryRefine, MeanMotionApartOfTheObjectsPixels) {
  const Scene s;
  cv::Mat mask(100, 200, CV_8U, cv::Scalar(0));
  mask(cv::Rect(64, 30, 60, 40)).setTo(255);
  // 0.08 m at 2 m with f = 100 px: 4 px.
  EXPECT_NEAR(meanMotionApart(mask, s.depth, s.rig, s.views[0].T_static, s.views[0].T_object), 4.0, 1e-3);
  EXPECT_DOUBLE_EQ(meanMotionApart(mask, s.depth, s.rig, SE3::Identity(), SE3::Identity()), 0.0);
  EXPECT_DOUBLE_EQ(meanMotionApart(cv::Mat::zeros(100, 200, CV_8U), s.depth, s.rig, SE3::Identity(),
                                   s.views[0].T_object),
                   0.0);
}

}  // namespace
}  // namespace dymslam
