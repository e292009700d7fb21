#include "dymslam/io/zed_conf.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "dymslam/io/stereo_rectifier.h"
#include "io_test_util.h"

namespace dymslam {
namespace {

using test::contains;
using test::TempDir;

// A factory file in the format Stereolabs ships (values made up, per-resolution
// intrinsics scale with the image size).
const char* kConf = R"([LEFT_CAM_2K]
fx=1400.5
fy=1400.25
cx=1110.75
cy=625.5
k1=-0.171
k2=0.0254
p1=0.0003
p2=-0.0001
k3=0.0011

[RIGHT_CAM_2K]
fx=1399.5
fy=1399.75
cx=1098.25
cy=630.5
k1=-0.169
k2=0.0249
p1=0.0002
p2=0.0001
k3=0.0009

[LEFT_CAM_FHD]
fx=1400.5
fy=1400.25
cx=966.75
cy=544.5
k1=-0.171
k2=0.0254
p1=0.0003
p2=-0.0001
k3=0.0011

[RIGHT_CAM_FHD]
fx=1399.5
fy=1399.75
cx=954.25
cy=549.5
k1=-0.169
k2=0.0249
p1=0.0002
p2=0.0001
k3=0.0009

[LEFT_CAM_HD]
fx=700.25
fy=700.125
cx=646.375
cy=362.25
k1=-0.171
k2=0.0254
p1=0.0003
p2=-0.0001
k3=0.0011

[RIGHT_CAM_HD]
fx=699.75
fy=699.875
cx=640.125
cy=364.75
k1=-0.169
k2=0.0249
p1=0.0002
p2=0.0001
k3=0.0009

[LEFT_CAM_VGA]
fx=350.125
fy=350.0625
cx=339.1875
cy=190.125
k1=-0.171
k2=0.0254
p1=0.0003
p2=-0.0001
k3=0.0011

[RIGHT_CAM_VGA]
fx=349.875
fy=349.9375
cx=336.0625
cy=191.375
k1=-0.169
k2=0.0249
p1=0.0002
p2=0.0001
k3=0.0009

[STEREO]
Baseline=119.87
TY=0.215
TZ=-0.412
CV_2K=0.0061
CV_FHD=0.0061
CV_HD=0.0062
CV_VGA=0.0063
RX_2K=0.0021
RX_FHD=0.0021
RX_HD=0.0022
RX_VGA=0.0023
RZ_2K=-0.0011
RZ_FHD=-0.0011
RZ_HD=-0.0012
RZ_VGA=-0.0013

[MISC]
Sensor_ID=0
)";

TEST(ZedConf, ResolutionNames) {
  EXPECT_EQ(*parseZedResolution("vga"), ZedResolution::kVGA);
  EXPECT_EQ(*parseZedResolution("HD720"), ZedResolution::kHD720);
  EXPECT_EQ(*parseZedResolution("hd1080"), ZedResolution::kHD1080);
  EXPECT_EQ(*parseZedResolution("2K"), ZedResolution::kHD2K);
  EXPECT_FALSE(parseZedResolution("4k").ok());
  EXPECT_EQ(zedWidth(ZedResolution::kHD2K), 2208);
  EXPECT_EQ(zedHeight(ZedResolution::kHD2K), 1242);
  EXPECT_EQ(zedWidth(ZedResolution::kVGA), 672);
  EXPECT_EQ(zedHeight(ZedResolution::kHD1080), 1080);
}

TEST(ZedConf, ParsesPerResolutionValues) {
  auto vga = parseZedConf(kConf, "SN1234.conf", ZedResolution::kVGA);
  ASSERT_TRUE(vga.ok()) << vga.message();
  EXPECT_FALSE(vga->rectified);
  EXPECT_EQ(vga->left.width, 672);
  EXPECT_EQ(vga->left.height, 376);
  EXPECT_DOUBLE_EQ(vga->left.fx, 350.125);
  EXPECT_DOUBLE_EQ(vga->left.cy, 190.125);
  EXPECT_DOUBLE_EQ(vga->right.cx, 336.0625);
  ASSERT_EQ(vga->left.dist.size(), 5u);
  EXPECT_DOUBLE_EQ(vga->left.dist[0], -0.171);   // k1
  EXPECT_DOUBLE_EQ(vga->left.dist[2], 0.0003);   // p1
  EXPECT_DOUBLE_EQ(vga->left.dist[4], 0.0011);   // k3
  EXPECT_DOUBLE_EQ(vga->right.dist[3], 0.0001);  // p2
  // mm -> m
  EXPECT_NEAR(vga->T_left_right.translation().x(), 0.11987, 1e-12);
  EXPECT_NEAR(vga->T_left_right.translation().y(), 0.000215, 1e-12);
  EXPECT_NEAR(vga->T_left_right.translation().z(), -0.000412, 1e-12);
  // Rotation = Rodrigues(RX, CV, RZ) of the VGA entries.
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.0023, 0.0063, -0.0013), R);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(vga->T_left_right.linear()(i, j), R.at<double>(i, j), 1e-12);

  auto hd = parseZedConf(kConf, "SN1234.conf", ZedResolution::kHD720);
  ASSERT_TRUE(hd.ok()) << hd.message();
  EXPECT_EQ(hd->left.width, 1280);
  EXPECT_DOUBLE_EQ(hd->left.fx, 700.25);
  EXPECT_DOUBLE_EQ(hd->right.fy, 699.875);
  EXPECT_NEAR(rotationAngle(hd->T_left_right.linear()), std::sqrt(0.0022 * 0.0022 + 0.0062 * 0.0062 + 0.0012 * 0.0012), 1e-12);

  auto k2 = parseZedConf(kConf, "SN1234.conf", ZedResolution::kHD2K);
  ASSERT_TRUE(k2.ok()) << k2.message();
  EXPECT_EQ(k2->left.height, 1242);
  EXPECT_DOUBLE_EQ(k2->left.cx, 1110.75);
}

TEST(ZedConf, RectifiesToPlausibleRig) {
  auto c = parseZedConf(kConf, "SN1234.conf", ZedResolution::kVGA);
  ASSERT_TRUE(c.ok()) << c.message();
  auto r = StereoRectifier::create(*c);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_NEAR(r->rig().baseline, c->baseline(), 1e-9);
  EXPECT_NEAR(r->rig().fx, 350, 30);  // alpha 0 zooms in a little
  EXPECT_EQ(r->rig().width, 672);
}

TEST(ZedConf, ErrorsNameFileAndKey) {
  TempDir dir;
  std::string bad = kConf;
  bad.replace(bad.find("fx=350.125"), 10, "fx=abc");
  auto c = parseZedConf(bad, "SN9.conf", ZedResolution::kVGA);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(contains(c.message(), "SN9.conf")) << c.message();
  EXPECT_TRUE(contains(c.message(), "[LEFT_CAM_VGA] fx")) << c.message();

  std::string no_hd = kConf;
  no_hd.replace(no_hd.find("[RIGHT_CAM_HD]"), 14, "[RIGHT_CAM_XX]");
  auto h = parseZedConf(no_hd, "SN9.conf", ZedResolution::kHD720);
  ASSERT_FALSE(h.ok());
  EXPECT_TRUE(contains(h.message(), "[RIGHT_CAM_HD] missing")) << h.message();
  EXPECT_TRUE(parseZedConf(no_hd, "SN9.conf", ZedResolution::kVGA).ok());

  std::string no_baseline = kConf;
  no_baseline.replace(no_baseline.find("Baseline=119.87"), 15, "Baseline=0");
  auto b = parseZedConf(no_baseline, "SN9.conf", ZedResolution::kVGA);
  ASSERT_FALSE(b.ok());
  EXPECT_TRUE(contains(b.message(), "+x") || contains(b.message(), "baseline")) << b.message();

  auto missing = loadZedConf(dir / "SN0.conf", ZedResolution::kVGA);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(contains(missing.message(), "SN0.conf"));

  const std::string path = dir.write("SN1234.conf", kConf);
  auto ok = loadZedConf(path, ZedResolution::kHD1080);
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok->left.width, 1920);
}

}  // namespace
}  // namespace dymslam
