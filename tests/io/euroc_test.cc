#include "dymslam/io/euroc.h"

#include <cstdint>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "dymslam/io/sequence.h"
#include "dymslam/io/stereo_rectifier.h"
#include "io_test_util.h"
#include "rectification_check.h"

namespace dymslam {
namespace {

using test::contains;
using test::TempDir;

constexpr std::int64_t kT0 = 1403636579763555584LL;
constexpr std::int64_t kDt = 50000000LL;  // 50 ms

SE3 bodyToCam0() {
  SE3 T = SE3::Identity();
  T.linear() = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.0216, -0.0647, 0.0098);
  return T;
}

SE3 leftRight() {
  SE3 T = SE3::Identity();
  T.linear() = (Eigen::AngleAxisd(0.012, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(-0.004, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.11, 0.0004, -0.0008);
  return T;
}

std::string sensorYaml(const SE3& T_BS, const char* intr, const char* dist) {
  std::ostringstream ss;
  ss.precision(17);
  ss << "# General sensor definitions.\nsensor_type: camera\ncomment: VI-Sensor (synthetic)\n\n"
     << "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d M = T_BS.matrix();
  for (int i = 0; i < 4; ++i) {
    if (i) ss << "\n         ";
    for (int j = 0; j < 4; ++j) ss << M(i, j) << (i == 3 && j == 3 ? "]" : ", ");
  }
  ss << "\n\n# Camera specific definitions.\nrate_hz: 20\nresolution: [376, 240]\ncamera_model: pinhole\n"
     << "intrinsics: " << intr << " #fu, fv, cu, cv\n"
     << "distortion_model: radial-tangential\ndistortion_coefficients: " << dist << "\n";
  return ss.str();
}

// A tiny EuRoC tree: cam0 has frames 0..4, cam1 lacks frame 2 and has an extra one.
void writeTree(const TempDir& d, bool break_order = false) {
  d.write("mav0/cam0/sensor.yaml",
          sensorYaml(bodyToCam0(), "[230.0, 229.0, 185.0, 122.0]", "[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]"));
  d.write("mav0/cam1/sensor.yaml", sensorYaml(bodyToCam0() * leftRight(), "[229.5, 228.5, 190.0, 127.0]",
                                              "[-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]"));
  std::filesystem::create_directories(d / "mav0/cam0/data");
  std::filesystem::create_directories(d / "mav0/cam1/data");
  std::string csv0 = "#timestamp [ns],filename\n", csv1 = csv0;
  cv::Mat img(240, 376, CV_8UC1);
  for (int k = 0; k < 6; ++k) {
    const std::int64_t t = kT0 + k * kDt;
    const std::string name = std::to_string(t) + ".png";
    cv::randu(img, 0, 255);
    if (k < 5) {
      csv0 += std::to_string(t) + "," + name + "\n";
      cv::imwrite(d / ("mav0/cam0/data/" + name), img);
    }
    if (k != 2) {
      // cam1 stamps jitter by a few microseconds.
      csv1 += std::to_string(t + 3000) + "," + name + "\n";
      cv::imwrite(d / ("mav0/cam1/data/" + name), img);
    }
  }
  if (break_order) csv0 += std::to_string(kT0 + kDt) + ",late.png\n";
  d.write("mav0/cam0/data.csv", csv0);
  d.write("mav0/cam1/data.csv", csv1);
}

TEST(Euroc, SensorYamlAndCalibration) {
  TempDir d;
  writeTree(d);
  auto cam = loadEurocSensor(d / "mav0/cam0/sensor.yaml");
  ASSERT_TRUE(cam.ok()) << cam.message();
  EXPECT_EQ(cam->intrinsics.width, 376);
  EXPECT_EQ(cam->intrinsics.height, 240);
  EXPECT_DOUBLE_EQ(cam->intrinsics.fy, 229.0);
  EXPECT_DOUBLE_EQ(cam->intrinsics.cx, 185.0);
  ASSERT_EQ(cam->intrinsics.dist.size(), 4u);
  EXPECT_DOUBLE_EQ(cam->intrinsics.dist[3], 1.76187114e-05);
  EXPECT_TRUE(cam->T_BS.isApprox(bodyToCam0(), 1e-12));

  auto c = loadEurocCalibration(d / "mav0/cam0/sensor.yaml", d / "mav0/cam1/sensor.yaml");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->rectified);
  EXPECT_TRUE(c->T_left_right.isApprox(leftRight(), 1e-9));
  EXPECT_DOUBLE_EQ(c->right.fx, 229.5);

  auto r = StereoRectifier::create(*c);
  ASSERT_TRUE(r.ok()) << r.message();
  const test::RectificationErrors e = test::rectificationErrors(*c, *r);
  EXPECT_GT(e.used, 100);
  EXPECT_LT(e.max_row, 0.05);
  EXPECT_LT(e.max_disparity, 0.05);
}

TEST(Euroc, SequenceMatchesByTimestamp) {
  TempDir d;
  writeTree(d);
  auto seq = openSequence(d.path(), {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  const StereoSequence& s = **seq;
  EXPECT_EQ(s.format(), "euroc");
  ASSERT_EQ(s.size(), 4u);  // frame 2 has no right image, the extra right image no left
  EXPECT_NEAR(s.timestamp(0), 1403636579.763555584, 1e-6);
  EXPECT_NEAR(s.timestamp(1) - s.timestamp(0), 0.05, 1e-6);
  EXPECT_NEAR(s.timestamp(2) - s.timestamp(0), 0.15, 1e-6);
  EXPECT_EQ(s.frameName(0), std::to_string(kT0));
  EXPECT_EQ(s.frameName(2), std::to_string(kT0 + 3 * kDt));

  auto c = loadEurocCalibration(d / "mav0/cam0/sensor.yaml", d / "mav0/cam1/sensor.yaml");
  ASSERT_TRUE(c.ok());
  auto r = StereoRectifier::create(*c);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(s.rig().fx, r->rig().fx);
  EXPECT_DOUBLE_EQ(s.rig().baseline, r->rig().baseline);

  auto f = s.load(1);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->left.type(), CV_8UC1);
  EXPECT_EQ(f->left.size(), cv::Size(s.rig().width, s.rig().height));
  EXPECT_EQ(f->right.size(), f->left.size());
  EXPECT_EQ(f->index, 1u);
  EXPECT_DOUBLE_EQ(f->timestamp, s.timestamp(1));

  // Also found without the mav0 level.
  auto direct = openSequence(d / "mav0", {});
  ASSERT_TRUE(direct.ok()) << direct.message();
  EXPECT_EQ((*direct)->size(), 4u);
}

TEST(Euroc, BrokenInputs) {
  {
    TempDir d;
    writeTree(d, /*break_order=*/true);
    auto seq = openSequence(d.path(), {});
    ASSERT_FALSE(seq.ok());
    EXPECT_TRUE(contains(seq.message(), "cam0/data.csv")) << seq.message();
    EXPECT_TRUE(contains(seq.message(), "line 7")) << seq.message();
  }
  {
    TempDir d;
    writeTree(d);
    d.write("mav0/cam1/sensor.yaml", "T_BS:\n  data: [1, 0, 0]\nresolution: [376, 240]\n");
    auto seq = openSequence(d.path(), {});
    ASSERT_FALSE(seq.ok());
    EXPECT_TRUE(contains(seq.message(), "cam1/sensor.yaml")) << seq.message();
    EXPECT_TRUE(contains(seq.message(), "intrinsics: missing")) << seq.message();
    EXPECT_TRUE(contains(seq.message(), "T_BS.data")) << seq.message();
  }
  {
    TempDir d;
    writeTree(d);
    d.write("mav0/cam0/data.csv", "#timestamp [ns],filename\n12x,a.png\n");
    auto seq = openSequence(d.path(), {});
    ASSERT_FALSE(seq.ok());
    EXPECT_TRUE(contains(seq.message(), "line 2")) << seq.message();
  }
  {
    TempDir d;
    writeTree(d);
    d.write("mav0/cam1/data.csv", "#timestamp [ns],filename\n5,a.png\n");  // nothing matches
    auto seq = openSequence(d.path(), {});
    ASSERT_FALSE(seq.ok());
    EXPECT_TRUE(contains(seq.message(), "zero frames")) << seq.message();
  }
}

}  // namespace
}  // namespace dymslam
