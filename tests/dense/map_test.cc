#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <tuple>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "dymslam/eval/map_metrics.h"
#include "dymslam/dense/object_model.h"
#include "dymslam/core/ply_io.h"
#include "dymslam/dense/scene_export.h"
#include "dymslam/dense/voxel_map.h"
#include "map_test_util.h"

namespace dymslam {
namespace {

using test::colourImage;
using test::constDepth;
using test::smallRig;

SE3 pose(double yaw, const Eigen::Vector3d& t) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

TEST(StaticMap, FusesStaticPixelsWhereTheyBelong) {
  const StereoRig rig = smallRig();
  DenseParams p;
  p.voxel_size = 0.02;
  StaticVoxelMap map(p);
  const cv::Mat depth = constDepth(rig, 3.0f);
  cv::Mat labels(rig.height, rig.width, CV_8U, cv::Scalar(0));
  const cv::Rect obj(60, 40, 40, 30);
  labels(obj).setTo(1);
  const SE3 T_wc = pose(0.3, Eigen::Vector3d(1, 0.2, -0.5));
  const int fused = map.integrate(depth, colourImage(rig), labels, T_wc, rig);
  EXPECT_GT(fused, 0.8 * (rig.width * rig.height - obj.area()) - 2000);
  ASSERT_GT(map.size(), 1000u);
  const ColoredCloud c = map.cloud(1);
  const SE3 T_cw = T_wc.inverse();
  cv::Rect grown(obj.x - p.label_border, obj.y - p.label_border, obj.width + 2 * p.label_border,
                 obj.height + 2 * p.label_border);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d pc = T_cw * c.xyz[i].cast<double>();
    ASSERT_NEAR(pc.z(), 3.0, 1e-4);  // on the plane (voxel means of plane points)
    const double u = rig.fx * pc.x() / pc.z() + rig.cx, v = rig.fy * pc.y() / pc.z() + rig.cy;
    ASSERT_GT(u, -1);
    ASSERT_LT(u, rig.width);
    // Never inside the object region (a voxel mean lies within one voxel of its pixels).
    const double vox_px = p.voxel_size * rig.fx / 3.0;
    const bool inside = u > grown.x + vox_px && u < grown.br().x - vox_px && v > grown.y + vox_px &&
                        v < grown.br().y - vox_px;
    ASSERT_FALSE(inside) << u << " " << v;
  }
  // Colour is averaged from the image: a point near pixel (10, 10) has colour ~ (100, 10, 10) rgb.
  bool found = false;
  for (std::size_t i = 0; i < c.size() && !found; ++i) {
    const Eigen::Vector3d pc = T_cw * c.xyz[i].cast<double>();
    const double u = rig.fx * pc.x() / pc.z() + rig.cx, v = rig.fy * pc.y() / pc.z() + rig.cy;
    if (std::abs(u - 10) < 0.6 && std::abs(v - 10) < 0.6) {
      found = true;
      EXPECT_NEAR(c.rgb[i][2], 10, 2);
      EXPECT_NEAR(c.rgb[i][1], 10, 2);
      EXPECT_EQ(c.rgb[i][0], 100);
    }
  }
  EXPECT_TRUE(found);
  // A second view of the same plane adds no new voxels where it overlaps (same world surface).
  const std::size_t before = map.size();
  map.integrate(depth, colourImage(rig), labels, T_wc, rig);
  EXPECT_EQ(map.size(), before);
  EXPECT_GT(map.memoryBytes(), before * 40);
}

TEST(StaticMap, CarvingRemovesSeenThroughPointsOnly) {
  const StereoRig rig = smallRig();
  DenseParams p;
  p.voxel_size = 0.02;
  p.carve_min_votes = 2;
  StaticVoxelMap map(p);
  const SE3 T = SE3::Identity();
  // Keyframe 1: background at 4 m, a (mislabelled) blob at 2 m, a far patch at 6 m.
  cv::Mat d1 = constDepth(rig, 4.0f);
  const cv::Rect blob(30, 30, 30, 30), far(100, 60, 30, 30);
  d1(blob).setTo(2.0f);
  d1(far).setTo(6.0f);
  map.update(d1, colourImage(rig), cv::Mat(), T, rig);
  auto count = [&](double zlo, double zhi) {
    int n = 0;
    for (const auto& q : map.cloud(1).xyz) n += q.z() > zlo && q.z() < zhi;
    return n;
  };
  const int blob0 = count(1.9, 2.1), bg0 = count(3.9, 4.1), far0 = count(5.9, 6.1);
  ASSERT_GT(blob0, 100);
  ASSERT_GT(far0, 50);
  // Keyframes 2 and 3 (camera moved sideways): the blob is gone, the background is seen
  // through where it was; something stands in front of the far patch (at 4 m).
  cv::Mat d2 = constDepth(rig, 4.0f);
  const SE3 T2 = pose(0, Eigen::Vector3d(0.05, 0, 0));
  EXPECT_EQ(map.carve(d2, T2, rig), 0);  // one vote is not enough
  EXPECT_EQ(count(1.9, 2.1), blob0);
  const int removed = map.carve(d2, T2, rig);
  EXPECT_GT(removed, 0.8 * blob0);
  EXPECT_LT(count(1.9, 2.1), 0.2 * blob0);
  EXPECT_EQ(count(5.9, 6.1), far0);        // behind the observed surface: kept
  EXPECT_GE(count(3.9, 4.1), bg0 - 5);     // consistent background: kept
  // A well supported point survives two see-through votes.
  StaticVoxelMap m2(p);
  for (int i = 0; i < 3; ++i) m2.update(d1, colourImage(rig), cv::Mat(), T, rig);
  const std::size_t s2 = m2.size();
  m2.carve(d2, T2, rig);
  m2.carve(d2, T2, rig);
  EXPECT_EQ(m2.size(), s2);
}

// Carving visits only the blocks in view: its result must equal the per-voxel rule applied to
// every voxel (brute force over the exported points), for views that see part of the map, none
// of it (camera turned away) or have it behind them.
TEST(StaticMap, CarvingInViewMatchesTheRuleOnEveryVoxel) {
  const StereoRig rig = smallRig();
  DenseParams p;
  p.voxel_size = 0.02;
  p.carve_min_votes = 1;
  p.map_min_support = 1;
  StaticVoxelMap map(p);
  // A wide wall at 3 m seen from three positions along x (each view covers 4 m of it).
  // Views that do not overlap: every voxel has the support 1 of its creation.
  for (double x : {-4.1, 0.0, 4.1}) map.update(constDepth(rig, 3.0f), colourImage(rig), cv::Mat(), pose(0, {x, 0, 0}), rig);
  const std::size_t all = map.size();
  ASSERT_GT(all, 20000u);
  // The rule for each voxel of a constant-depth view: its mean projects inside the image's inner
  // part with a disparity above the observed one by more than the margin.
  auto expectedRemoved = [&](const SE3& T, float z_obs) {
    const SE3 T_cw = T.inverse();
    int n = 0;
    for (const auto& q : map.cloud(0).xyz) {
      const Eigen::Vector3d pc = T_cw * q.cast<double>();
      if (pc.z() <= p.min_depth) continue;
      const long u = std::lround(rig.fx * pc.x() / pc.z() + rig.cx), v = std::lround(rig.fy * pc.y() / pc.z() + rig.cy);
      const bool inside = u >= 1 && u < rig.width - 1 && v >= 1 && v < rig.height - 1;
      n += inside && rig.bf() / pc.z() > rig.bf() / z_obs + p.carve_margin_disparity;
    }
    return n;
  };
  // Turned away (looking backwards) and standing behind the wall looking away: nothing carved.
  EXPECT_EQ(expectedRemoved(pose(M_PI, {0, 0, 0}), 8.0f), 0);
  EXPECT_EQ(map.carve(constDepth(rig, 8.0f), pose(M_PI, {0, 0, 0}), rig), 0);
  EXPECT_EQ(map.carve(constDepth(rig, 8.0f), pose(0, {0, 0, 3.5}), rig), 0);
  EXPECT_EQ(map.size(), all);
  // Views that see part of the wall (one obliquely, turned by 70 degrees), observing beyond it.
  std::size_t left = all;
  for (const SE3& T : {pose(0.2, {1.0, 0.1, 0}), pose(1.2, {-3.0, 0, 0.5})}) {
    const int expected = expectedRemoved(T, 6.0f);
    EXPECT_GT(expected, 1000);
    EXPECT_LT(expected, static_cast<int>(left) - 1000);  // part of the map is out of view
    EXPECT_EQ(map.carve(constDepth(rig, 6.0f), T, rig), expected);
    left -= expected;
    EXPECT_EQ(map.size(), left);
  }
  EXPECT_EQ(map.cloud(0).size(), map.size());
}

// Statistical outlier removal: a few stray object pixels far in front of the object's face are
// dropped, the face is kept; without the filter the strays stay (the test can fail).
TEST(ObjectModelFusion, OutlierRemovalDropsStrayPoints) {
  const StereoRig rig = smallRig();
  auto fuse = [&](int outlier_k) {
    DenseParams p;
    p.object_voxel_size = 0.01;
    p.object_outlier_k = outlier_k;
    ObjectModel model(1, p);
    cv::Mat depth = constDepth(rig, 5.0f);
    cv::Mat labels(rig.height, rig.width, CV_32S, cv::Scalar(0));
    labels(cv::Rect(40, 30, 80, 60)).setTo(1);
    depth(cv::Rect(40, 30, 80, 60)).setTo(2.0f);
    for (const cv::Point c : {cv::Point(30, 20), cv::Point(130, 100), cv::Point(20, 100)}) {
      labels(cv::Rect(c.x - 2, c.y - 2, 5, 5)).setTo(1);  // small clusters at 1 m, far from the face
      depth(cv::Rect(c.x - 2, c.y - 2, 5, 5)).setTo(1.0f);
    }
    model.integrate(depth, colourImage(rig), labels, SE3::Identity(), SE3::Identity(), rig);
    int face = 0, stray = 0;
    for (const auto& q : model.cloud().xyz) (std::abs(q.z() - 2.0) < 0.01 ? face : stray) += 1;
    return std::make_pair(face, stray);
  };
  const auto [face0, stray0] = fuse(0);
  const auto [face, stray] = fuse(16);
  ASSERT_GT(stray0, 10);
  EXPECT_EQ(stray, 0);
  EXPECT_GT(face, 0.95 * face0);
}

TEST(ObjectModelFusion, PointsStayFixedInTheObjectFrame) {
  const StereoRig rig = smallRig();
  DenseParams p;
  p.object_voxel_size = 0.01;
  ObjectModel model(2, p);
  // The object is a 0.6 x 0.4 m plane patch z_obj = 0 facing the camera; it moves between
  // keyframes (the camera stays).
  cv::Mat labels;
  for (int k = 0; k < 3; ++k) {
    const double zo = 2.0 + 0.1 * k;
    SE3 T_wo = SE3::Identity();
    T_wo.translation() = Eigen::Vector3d(0.02 * k, 0, zo);
    cv::Mat depth = constDepth(rig, 5.0f);
    labels = cv::Mat(rig.height, rig.width, CV_32S, cv::Scalar(0));
    for (int y = 0; y < rig.height; ++y)
      for (int x = 0; x < rig.width; ++x) {
        const double X = (x - rig.cx) * zo / rig.fx - 0.02 * k, Y = (y - rig.cy) * zo / rig.fy;
        if (std::abs(X) < 0.3 && std::abs(Y) < 0.2) {
          labels.at<int>(y, x) = 2;
          depth.at<float>(y, x) = static_cast<float>(zo);
        }
      }
    EXPECT_GT(model.integrate(depth, colourImage(rig), labels, SE3::Identity(), T_wo, rig), 0);
  }
  ASSERT_GT(model.size(), 1000u);
  for (const auto& q : model.cloud().xyz) {
    ASSERT_NEAR(q.z(), 0.0, 1e-3);  // on the object's face
    ASSERT_LT(std::abs(q.x()), 0.31);
    ASSERT_LT(std::abs(q.y()), 0.21);
  }
  // Voxel filtered: no two points within one voxel cell.
  std::set<std::tuple<int, int, int>> cells;
  for (const auto& q : model.cloud().xyz)
    cells.insert({int(std::floor(q.x() / 0.01)), int(std::floor(q.y() / 0.01)), int(std::floor(q.z() / 0.01))});
  EXPECT_EQ(cells.size(), model.size());
  // Pixels of other labels never enter.
  ObjectModel other(3, p);
  EXPECT_EQ(other.integrate(constDepth(rig, 2.f), colourImage(rig), labels, SE3::Identity(), SE3::Identity(), rig), 0);
}

TEST(Ply, RoundTrip) {
  ColoredCloud c;
  c.xyz = {{1.5f, -2.f, 3.25f}, {0.f, 0.f, 0.f}, {-1e3f, 7.f, 0.125f}};
  c.rgb = {{{255, 0, 10}}, {{1, 2, 3}}, {{9, 8, 7}}};
  const std::string path = std::string(::testing::TempDir()) + "dense_ply_test.ply";
  ASSERT_TRUE(writePly(path, c).ok());
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(all.find("element vertex 3\n"), std::string::npos);
  EXPECT_NE(all.find("property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"), std::string::npos);
  EXPECT_EQ(all.size(), plyBytes(3));
  const std::size_t body = all.find("end_header\n") + 11;
  EXPECT_EQ(all.size() - body, 3u * 15);
  float x;
  std::memcpy(&x, &all[body + 15 * 2], 4);
  EXPECT_EQ(x, -1e3f);
  EXPECT_EQ(static_cast<unsigned char>(all[body + 12]), 255);
  Result<ColoredCloud> r = readPly(path);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->xyz, c.xyz);
  EXPECT_EQ(r->rgb, c.rgb);
  // Truncated file: the error names it.
  std::ofstream(path, std::ios::binary) << all.substr(0, all.size() - 4);
  Result<ColoredCloud> bad = readPly(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find(path), std::string::npos);
  std::remove(path.c_str());
}

TEST(Ply, AHeaderCountBeyondTheFileIsAnErrorNotAnAllocation) {
  // (4000000000 vertices or -1 made readPly allocate from the header: bad_alloc / length_error)
  const std::string path = std::string(::testing::TempDir()) + "dense_ply_count_test.ply";
  const std::string props =
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nend_header\n";
  for (const char* count : {"4000000000", "-1", "18446744073709551615", "2", "abc", ""}) {
    std::ofstream(path, std::ios::binary) << "ply\nformat binary_little_endian 1.0\nelement vertex " << count << "\n"
                                          << props << std::string(15, '\0');  // one vertex
    Result<ColoredCloud> r = Error{"not run"};
    ASSERT_NO_THROW(r = readPly(path)) << count;
    EXPECT_FALSE(r.ok()) << count;
    EXPECT_NE(r.message().find(path), std::string::npos) << r.message();
  }
  std::ofstream(path, std::ios::binary) << "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" << props
                                        << std::string(15, '\0');
  ASSERT_TRUE(readPly(path).ok());
  std::remove(path.c_str());
}

TEST(SceneExport, PlacesObjectsAndWritesMasks) {
  ColoredCloud st, obj;
  st.xyz = {{0, 0, 1}};
  st.rgb = {{{1, 1, 1}}};
  obj.xyz = {{0.1f, 0, 0}};
  obj.rgb = {{{2, 2, 2}}};
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  const ColoredCloud s = sceneAt(st, {{1, &obj}, {2, &obj}}, {{1, T}});
  ASSERT_EQ(s.size(), 2u);  // object 2 has no pose at that time
  EXPECT_NEAR(s.xyz[1].x(), 1.0, 1e-6);
  EXPECT_NEAR(s.xyz[1].y(), 2.1, 1e-6);
  EXPECT_NEAR(s.xyz[1].z(), 3.0, 1e-6);

  const std::string dir = ::testing::TempDir();
  cv::Mat small(4, 5, CV_32S, cv::Scalar(0)), big(4, 5, CV_32S, cv::Scalar(0));
  small.at<int>(1, 1) = 3;
  big.at<int>(2, 2) = 300;
  ASSERT_TRUE(writeMaskPng(dir + "m8.png", small).ok());
  ASSERT_TRUE(writeMaskPng(dir + "m16.png", big).ok());
  const cv::Mat a = cv::imread(dir + "m8.png", cv::IMREAD_UNCHANGED), b = cv::imread(dir + "m16.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(a.type(), CV_8U);
  EXPECT_EQ(a.at<std::uint8_t>(1, 1), 3);
  EXPECT_EQ(b.type(), CV_16U);
  EXPECT_EQ(b.at<std::uint16_t>(2, 2), 300);
  EXPECT_FALSE(writeMaskPng(dir + "neg.png", cv::Mat(2, 2, CV_32S, cv::Scalar(-1))).ok());
}

TEST(MapMetrics, GhostsAndConsistency) {
  const StereoRig rig = smallRig();
  GtDepthFrame f;
  f.depth = cv::Mat(rig.height, rig.width, CV_16U, cv::Scalar(4000));
  f.mask = cv::Mat(rig.height, rig.width, CV_8U, cv::Scalar(0));
  f.mask(cv::Rect(0, 0, 20, 20)).setTo(255);
  std::vector<Eigen::Vector3f> pts = {
      {0, 0, 4.02f},            // consistent
      {0.1f, 0, 2.f},           // ghost: far in front
      {0, 0.1f, 6.f},           // behind: neither
      {0, 0, -1.f},             // behind the camera: not evaluated
      {-2.7f, -2.f, 4.f},       // lands on an ambiguous pixel: not evaluated
  };
  const GhostStats s = staticMapGhostStats(pts, {f, f}, rig, 1.0);
  EXPECT_EQ(s.points, 5u);
  EXPECT_EQ(s.evaluated, 3u);
  EXPECT_EQ(s.ghosts, 1u);
  EXPECT_EQ(s.evaluated_static, 3u);
  EXPECT_EQ(s.consistent, 1u);
  EXPECT_EQ(s.landings, 6u);
  EXPECT_EQ(s.consistent_landings, 2u);
}

}  // namespace
}  // namespace dymslam
