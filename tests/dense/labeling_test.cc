#include <gtest/gtest.h>

#include "common/dev_rig.h"
#include "dymslam/dense/labeling.h"

namespace dymslam {
namespace {

// A crafted 4x1 strip of superpixels, each 10x10 px, with hand-set statistics.
Superpixels strip(int n) {
  Superpixels sp;
  sp.labels = cv::Mat(10, 10 * n, CV_32S);
  for (int x = 0; x < 10 * n; ++x) sp.labels.col(x).setTo(x / 10);
  sp.sp.resize(n);
  for (int k = 0; k < n; ++k) {
    sp.sp[k].x = 10 * k + 4.5f;
    sp.sp[k].y = 4.5f;
    sp.sp[k].count = 100;
  }
  sp.w_colour = 1.0 / 100;
  sp.w_space = 1.0 / 100;
  sp.w_depth = 1.0 / 0.0016;
  sp.step = 10;
  return sp;
}

// A 200 x 100 px camera, f = 100 px, baseline 0.1 m.
StereoRig smallRig() { return test::centredRig(200, 100, 100, 0.1); }

TEST(Labels, MajorityVoteInsideSuperpixels) {
  Superpixels sp = strip(3);
  std::vector<LabelledPoint> pts = {
      {{2, 2}, 1}, {{3, 5}, 1}, {{4, 6}, 0},   // sp 0: 1 wins
      {{12, 2}, 2}, {{13, 3}, 0},              // sp 1: tie -> static
      {{22, 2}, 2}, {{23, 3}, 1},              // sp 2: tie between objects -> smaller id
      {{500, 5}, 1}, {{25, 5}, -1},            // off the image / ignored
  };
  const std::vector<int> l = voteSuperpixelLabels(sp, pts, 5);
  EXPECT_EQ(l, (std::vector<int>{1, 0, 1}));
}

TEST(Labels, KnnUsesColourPositionAndInverseDepth) {
  Superpixels sp = strip(6);
  // Superpixel 5 has no features. Its nearest in position is 4 (static), but in colour and
  // inverse depth it matches 0, 1, 2 (object 3).
  for (int k : {0, 1, 2, 5}) {
    sp.sp[k].L = 200;
    sp.sp[k].inv_depth = 0.5f;
  }
  for (int k : {3, 4}) {
    sp.sp[k].L = 50;
    sp.sp[k].inv_depth = 0.2f;
  }
  std::vector<LabelledPoint> pts;
  for (int k : {0, 1, 2}) pts.push_back({{10.f * k + 5, 5}, 3});
  for (int k : {3, 4}) pts.push_back({{10.f * k + 5, 5}, 0});
  EXPECT_EQ(voteSuperpixelLabels(sp, pts, 3)[5], 3);
  // With k = 1 the nearest (superpixel 2, 3 steps away but the same colour/depth) decides.
  EXPECT_EQ(voteSuperpixelLabels(sp, pts, 1)[5], 3);
  // Same colour and depth everywhere: position decides (4 and 3 are nearest, static).
  for (int k = 0; k < 6; ++k) sp.sp[k].L = 100, sp.sp[k].inv_depth = 0.3f;
  EXPECT_EQ(voteSuperpixelLabels(sp, pts, 1)[5], 0);
  EXPECT_EQ(voteSuperpixelLabels(sp, pts, 2)[5], 0);
  // No points at all: everything static.
  EXPECT_EQ(voteSuperpixelLabels(sp, {}, 3), std::vector<int>(6, 0));
}

TEST(Labels, ProjectedMaskRuleKeepsOnlyMostlyInsideSuperpixels) {
  Superpixels sp = strip(4);
  std::vector<int> labels = {1, 1, 2, 0};
  cv::Mat m1(10, 40, CV_8U, cv::Scalar(0));
  m1(cv::Rect(0, 0, 10, 10)).setTo(255);   // sp 0 fully inside
  m1(cv::Rect(10, 0, 10, 9)).setTo(255);   // sp 1: 90 % inside
  std::map<int, cv::Mat> masks = {{1, m1}};
  std::vector<int> a = labels;
  EXPECT_EQ(applyProjectedMaskRule(sp, masks, 0.9, &a), 0);
  EXPECT_EQ(a, labels);  // object 2 has no mask (model too small): untouched
  m1(cv::Rect(10, 8, 10, 1)).setTo(0);     // sp 1: 80 % inside -> static
  std::vector<int> b = labels;
  EXPECT_EQ(applyProjectedMaskRule(sp, masks, 0.9, &b), 1);
  EXPECT_EQ(b, (std::vector<int>{1, 0, 2, 0}));
  const cv::Mat img = labelImage(sp, b);
  EXPECT_EQ(img.at<int>(5, 5), 1);
  EXPECT_EQ(img.at<int>(5, 25), 2);
  EXPECT_EQ(img.at<int>(5, 15), 0);
}

TEST(Labels, ProjectedMaskRuleSparesSuperpixelsWithEnoughOwnFeatures) {
  // Object 1's model has not seen superpixel 1 yet (outside its mask): with two of its own
  // features there, it keeps the label; superpixel 2, labelled 1 by the k-NN vote only
  // (no features), goes back to static.
  Superpixels sp = strip(4);
  cv::Mat m1(10, 40, CV_8U, cv::Scalar(0));
  m1(cv::Rect(0, 0, 10, 10)).setTo(255);
  const std::map<int, cv::Mat> masks = {{1, m1}};
  const std::vector<LabelledPoint> pts = {{cv::Point2f(3, 3), 1}, {cv::Point2f(12, 3), 1}, {cv::Point2f(15, 6), 1},
                                          {cv::Point2f(35, 5), 0}};
  std::vector<int> own;
  std::vector<int> labels = voteSuperpixelLabels(sp, pts, 1, &own);
  ASSERT_EQ(labels, (std::vector<int>{1, 1, 1, 0}));  // sp 2 by its nearest voted neighbour
  EXPECT_EQ(own, (std::vector<int>{1, 2, 0, 1}));
  std::vector<int> a = labels;
  EXPECT_EQ(applyProjectedMaskRule(sp, masks, 0.9, &a, &own, 2), 1);
  EXPECT_EQ(a, (std::vector<int>{1, 1, 0, 0}));
  std::vector<int> b = labels;  // without the exemption both outside superpixels go
  EXPECT_EQ(applyProjectedMaskRule(sp, masks, 0.9, &b, &own, 0), 2);
  EXPECT_EQ(b, (std::vector<int>{1, 0, 0, 0}));
  std::vector<int> c = labels;  // one feature is not enough at keep_votes = 2
  const std::vector<int> own1 = {1, 1, 0, 1};
  EXPECT_EQ(applyProjectedMaskRule(sp, masks, 0.9, &c, &own1, 2), 2);
}

// An object 2 m ahead, 0.4 m wide (object frame centred on it), whose mask spread onto the
// wall around it at the same depth: only the pixels within the box (+ margin) keep the label.
TEST(Labels, CropToTheObjectBoxSendsTheSpreadBackToStatic) {
  const StereoRig rig = smallRig();  // 200 x 100, f = 100
  cv::Mat depth(rig.height, rig.width, CV_32F, cv::Scalar(2.0f));
  cv::Mat labels(rig.height, rig.width, CV_32S, cv::Scalar(0));
  labels(cv::Rect(40, 20, 120, 60)).setTo(3);  // 2.4 m wide at 2 m: the object and the wall beside it
  labels(cv::Rect(90, 40, 20, 10)).setTo(5);   // another object's pixels are not touched
  depth(cv::Rect(150, 70, 10, 10)).setTo(0.0f);  // no depth: kept
  SE3 T_oc = SE3::Identity();
  T_oc.translation() = Eigen::Vector3d(0, 0, -2);  // object frame: its centre at 2 m ahead
  const Eigen::Vector3d lo(-0.2, -0.2, -0.1), hi(0.2, 0.2, 0.1);
  const int changed = cropObjectToBox(depth, 3, T_oc, rig, lo, hi, &labels);
  EXPECT_GT(changed, 0);
  for (int y = 0; y < rig.height; ++y)
    for (int x = 0; x < rig.width; ++x) {
      const int l = labels.at<int>(y, x);
      const double X = (x - rig.cx) * 2.0 / rig.fx, Y = (y - rig.cy) * 2.0 / rig.fy;
      const bool inside = std::abs(X) <= 0.2 && std::abs(Y) <= 0.2;
      if (x >= 90 && x < 110 && y >= 40 && y < 50) {
        EXPECT_EQ(l, 5);
      } else if (x >= 150 && x < 160 && y >= 70 && y < 80) {
        EXPECT_EQ(l, 3) << "pixels without depth keep the label";
      } else if (x >= 40 && x < 160 && y >= 20 && y < 80) {
        EXPECT_EQ(l, inside ? 3 : 0) << x << "," << y;
      } else {
        EXPECT_EQ(l, 0);
      }
    }
}

TEST(Labels, ProjectModelMaskCoversTheModel) {
  const StereoRig rig = smallRig();
  // A 0.4 x 0.4 m square of points every 1 cm, 2 m in front of the camera, in an object frame
  // shifted by (0.5, 0, 2).
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) pts.emplace_back(-0.2f + 0.01f * i, -0.2f + 0.01f * j, 0.f);
  SE3 T = SE3::Identity();
  T.translation() = Eigen::Vector3d(0.5, 0, 2);
  const cv::Mat m = projectModelMask(pts, T, rig, 0.01, 1, 5);
  // Projects to u in [0.3/2*100 + 99.5 ...]: x from 0.3 to 0.7 -> u 114.5..134.5, v 39.5..59.5.
  EXPECT_EQ(m.at<std::uint8_t>(50, 125), 255);
  EXPECT_EQ(m.at<std::uint8_t>(41, 116), 255);
  EXPECT_EQ(m.at<std::uint8_t>(50, 100), 0);
  EXPECT_EQ(m.at<std::uint8_t>(70, 125), 0);
  const int area = cv::countNonZero(m);
  EXPECT_GT(area, 18 * 18);
  EXPECT_LT(area, 26 * 26);
}

}  // namespace
// The object's warped mask behind a static surface nearer than it: those pixels leave the
// mask; where the static surface is behind it (or there is none), they stay.
TEST(Labels, WarpedMaskLosesThePixelsBehindANearerStaticSurface) {
  const StereoRig rig = smallRig();
  // Object: a 0.4 x 0.4 m square 3 m away (u 92.8..106.2, v 42.8..56.2). Static: a post
  // 6 cm wide at 2 m in front of its left part (u 91..94), and a wall at 5 m behind its right
  // part (u >= 99.5).
  std::vector<Eigen::Vector3f> obj, stat;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) obj.emplace_back(-0.2f + 0.01f * i, -0.2f + 0.01f * j, 0.f);
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 40; ++j) stat.emplace_back(-0.17f + 0.003f * i, -0.2f + 0.01f * j, 2.f);
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 60; ++j) stat.emplace_back(0.f + 0.01f * i, -0.3f + 0.01f * j, 5.f);
  SE3 T_co = SE3::Identity();
  T_co.translation() = Eigen::Vector3d(0, 0, 3);
  cv::Mat mask = projectModelMask(obj, T_co, rig, 0.01, 1, 3);
  const cv::Mat z_obj = projectDepth(obj, T_co, rig, 1), z_static = projectDepth(stat, SE3::Identity(), rig, 1);
  EXPECT_NEAR(z_obj.at<float>(50, 100), 3.f, 1e-4);
  EXPECT_NEAR(z_static.at<float>(50, 93), 2.f, 1e-4);   // the post
  EXPECT_NEAR(z_static.at<float>(50, 104), 5.f, 1e-4);  // the wall
  ASSERT_EQ(mask.at<std::uint8_t>(50, 94), 255);
  const int before = cv::countNonZero(mask);
  const int removed = removeOccluded(z_static, z_obj, 0.3, &mask);
  EXPECT_EQ(mask.at<std::uint8_t>(50, 94), 0) << "behind the post";
  EXPECT_EQ(mask.at<std::uint8_t>(50, 104), 255) << "in front of the wall";
  EXPECT_EQ(mask.at<std::uint8_t>(50, 97), 255) << "no static surface there";
  EXPECT_EQ(before - cv::countNonZero(mask), removed);
  EXPECT_GT(removed, 2 * 12);   // about 3 x 14 px
  EXPECT_LT(removed, 5 * 16);
  // A margin beyond the gap (1 m) keeps everything.
  cv::Mat again = projectModelMask(obj, T_co, rig, 0.01, 1, 3);
  EXPECT_EQ(removeOccluded(z_static, z_obj, 1.5, &again), 0);
}

TEST(Labels, FillGivesStaticSuperpixelsInsideTheMaskAtTheObjectsDepth) {
  Superpixels sp = strip(5);
  const float z[5] = {2.0f, 2.05f, 5.0f, 2.02f, 0.f};  // sp 4 without depth
  for (int k = 0; k < 5; ++k) sp.sp[k].inv_depth = z[k] > 0 ? 1.f / z[k] : 0.f;
  std::vector<int> labels = {1, 0, 0, 0, 0};
  cv::Mat m(10, 50, CV_8U, cv::Scalar(0));
  m(cv::Rect(0, 0, 30, 10)).setTo(255);   // sp 0-2 inside the object's projected model
  m(cv::Rect(30, 0, 10, 5)).setTo(255);   // sp 3 only half inside
  m(cv::Rect(40, 0, 10, 10)).setTo(255);  // sp 4 inside but without depth
  std::vector<int> a = labels;
  EXPECT_EQ(fillFromProjectedMasks(sp, {{1, m}}, 0.9, 0.1, &a), 1);
  EXPECT_EQ(a, (std::vector<int>{1, 1, 0, 0, 0}));  // sp 2 is the background behind (5 m)
  std::vector<int> b = labels;
  EXPECT_EQ(fillFromProjectedMasks(sp, {{1, m}}, 0.9, 0.01, &b), 0) << "depth outside the tolerance";
  EXPECT_EQ(fillFromProjectedMasks(sp, {}, 0.9, 0.1, &b), 0);
}

TEST(Labels, KeyframeObjectPixelsFollowTheObjectsMotion) {
  const StereoRig rig = smallRig();
  // Keyframe: object 3 covers the 20 x 20 px square u 90..109, v 40..59 at 2 m; a pixel of
  // it without depth is left out; object 5 elsewhere.
  cv::Mat labels(100, 200, CV_32S, cv::Scalar(0)), depth(100, 200, CV_32F, cv::Scalar(2.f));
  labels(cv::Rect(90, 40, 20, 20)).setTo(3);
  labels(cv::Rect(10, 10, 5, 5)).setTo(5);
  depth.at<float>(45, 95) = 0.f;
  SE3 T_co = SE3::Identity();  // object frame = keyframe camera, shifted
  T_co.translation() = Eigen::Vector3d(0, 0, 0.5);
  const std::vector<Eigen::Vector3f> pts = labelPixelsInObjectFrame(labels, depth, 3, T_co.inverse(), rig, 1);
  EXPECT_EQ(pts.size(), 399u);
  // Later frame: the object moved 0.2 m to the right (10 px at 2 m).
  SE3 T_co2 = T_co;
  T_co2.translation().x() += 0.2;
  const cv::Mat mask = projectModelMask(pts, T_co2, rig, 0.0, 1, 3);
  EXPECT_EQ(mask.at<std::uint8_t>(50, 115), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(50, 95), 0);
  // This frame's superpixel labels still put the object at the old place: replaced.
  cv::Mat now = labels.clone();
  const int changed = replaceObjectRegion(mask, 3, &now);
  EXPECT_GT(changed, 2 * 180);
  EXPECT_EQ(now.at<int>(50, 95), 0);
  EXPECT_EQ(now.at<int>(50, 115), 3);
  EXPECT_EQ(now.at<int>(12, 12), 5) << "other objects are kept";
  // Stride 2 keeps every second pixel in both directions.
  EXPECT_EQ(labelPixelsInObjectFrame(labels, depth, 3, T_co.inverse(), rig, 2).size(), 100u);
}

}  // namespace dymslam

namespace dymslam {
namespace {

// Object 1: a 40 x 40 block with a small static hole (36 px, enclosed), a big one (400 px, more
// than a quarter of its area) and a notch open to the outside; object 2 sits inside the small
// hole's neighbour. Only the small hole's static pixels join object 1.
TEST(Labels, SmallEnclosedStaticHolesJoinTheObject) {
  cv::Mat labels(80, 80, CV_32S, cv::Scalar(0));
  labels(cv::Rect(10, 10, 40, 40)).setTo(1);
  labels(cv::Rect(14, 14, 6, 6)).setTo(0);    // small hole
  labels(cv::Rect(26, 26, 20, 20)).setTo(0);  // big hole
  labels(cv::Rect(22, 14, 3, 3)).setTo(2);    // another object's pixels in a hole of their own
  labels(cv::Rect(10, 30, 8, 4)).setTo(0);    // notch from the left edge
  cv::Mat before = labels.clone();
  EXPECT_EQ(fillObjectHoles(0.25, &labels), 36);
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(14, 14, 6, 6)) != 1), 0) << "small hole filled";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(26, 26, 20, 20)) != 0), 0) << "big hole kept";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(10, 30, 8, 4)) != 0), 0) << "notch kept";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(22, 14, 3, 3)) != 2), 0) << "other object kept";
  EXPECT_EQ(fillObjectHoles(0.0, &before), 0) << "off";
}

TEST(Labels, SmallPiecesFarFromTheObjectBecomeStatic) {
  cv::Mat labels(80, 120, CV_32S, cv::Scalar(0));
  labels(cv::Rect(10, 10, 40, 40)).setTo(1);  // the body, 1600 px
  labels(cv::Rect(70, 10, 8, 8)).setTo(1);    // a blob 20 px away, 64 px
  labels(cv::Rect(53, 30, 6, 6)).setTo(1);    // a piece 3 px from the body
  labels(cv::Rect(70, 40, 20, 20)).setTo(1);  // a big piece (25 % of the body)
  labels(cv::Rect(90, 60, 5, 5)).setTo(2);    // another object: its own largest piece
  cv::Mat before = labels.clone();
  EXPECT_EQ(removeStrayComponents(0.1, 5.0, &labels), 64);
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(70, 10, 8, 8))), 0) << "far blob removed";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(53, 30, 6, 6)) != 1), 0) << "near piece kept";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(70, 40, 20, 20)) != 1), 0) << "big piece kept";
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(90, 60, 5, 5)) != 2), 0) << "other object kept";
  EXPECT_EQ(removeStrayComponents(0.0, 5.0, &before), 0) << "off";
}

// Keyframe pixels of an object that moves 10 px to the right: the object's own pixels carry
// its texture along, a strip of static wall taken into its keyframe mask does not, and lands on
// another part of the wall; those pixels leave the warped mask. When most pixels fail (the pose
// is off), none is dropped.
TEST(Labels, WarpedKeyframePixelsMustKeepTheirGreyLevel) {
  const StereoRig rig = smallRig();
  // keyframe grey: the wall is a ramp in u (2 levels per px); the object (u 90..109) a
  // checkerboard of 40 / 200 in 4 px cells
  cv::Mat kf(100, 200, CV_32F), now(100, 200, CV_32F);
  auto object_grey = [](int u, int v) { return ((u / 4 + v / 4) % 2) ? 200.f : 40.f; };
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 200; ++u) {
      kf.at<float>(v, u) = (u >= 90 && u < 110 && v >= 40 && v < 60) ? object_grey(u - 90, v - 40) : 2.f * u;
      now.at<float>(v, u) = (u >= 100 && u < 120 && v >= 40 && v < 60) ? object_grey(u - 100, v - 40) : 2.f * u;
    }
  cv::Mat labels(100, 200, CV_32S, cv::Scalar(0)), depth(100, 200, CV_32F, cv::Scalar(2.f));
  labels(cv::Rect(90, 40, 20, 20)).setTo(3);
  labels(cv::Rect(80, 40, 10, 20)).setTo(3);  // spill: the wall left of it
  SE3 T_co = SE3::Identity();
  std::vector<float> values;
  const std::vector<Eigen::Vector3f> pts = labelPixelsInObjectFrame(labels, depth, 3, T_co, rig, 1, kf, &values);
  ASSERT_EQ(values.size(), pts.size());
  ASSERT_EQ(pts.size(), 600u);
  SE3 T_co2 = T_co;
  T_co2.translation().x() += 0.2;  // 10 px at 2 m
  const std::vector<Eigen::Vector3f> kept = photoConsistentPoints(pts, values, T_co2, rig, now, 12.0, 1);
  // the object's 400 stay; of the wall strip (moved onto the object's old place and the wall
  // 20 grey levels brighter) none
  EXPECT_EQ(kept.size(), 400u);
  const cv::Mat mask = projectModelMask(kept, T_co2, rig, 0.0, 1, 1);
  EXPECT_EQ(mask.at<std::uint8_t>(50, 110), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(50, 95), 0) << "the spill did not come along";
  // off: all kept
  EXPECT_EQ(photoConsistentPoints(pts, values, T_co2, rig, now, 0.0, 1).size(), 600u);
  // a pose 5 px off: most pixels miss, so none is dropped when at least half must match
  SE3 T_off = T_co2;
  T_off.translation().y() += 0.1;
  EXPECT_LT(photoConsistentPoints(pts, values, T_off, rig, now, 12.0, 1).size(), 300u);
  EXPECT_EQ(photoConsistentPoints(pts, values, T_off, rig, now, 12.0, 1, 0.5).size(), 600u);
}

}  // namespace
}  // namespace dymslam
