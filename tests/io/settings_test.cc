#include "dymslam/io/orbslam_settings.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "dymslam/io/sequence.h"
#include "dymslam/io/stereo_rectifier.h"
#include "common/temp_dir.h"
#include "io_test_util.h"
#include "rectification_check.h"

namespace dymslam {
namespace {

using test::contains;
using test::TempDir;

Result<StereoCalibration> fromText(const std::string& yaml) {
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  return readOrbSlamSettings(fs.root(), "mem.yaml");
}

TEST(OrbSlamSettings, ATopLevelThatIsNoMapIsAnErrorNotACrash) {
  // (a list, a scalar or an empty document aborted in cv::FileNode::operator[])
  for (const char* text : {"%YAML:1.0\n- 1\n- 2\n", "%YAML:1.0\n"}) {
    Result<StereoCalibration> c = Error{"not run"};
    ASSERT_NO_THROW(c = fromText(text)) << text;
    EXPECT_FALSE(c.ok()) << text;
    EXPECT_TRUE(contains(c.message(), "mem.yaml")) << c.message();
  }
  TempDir dir;
  const std::string p = dir.path() + "/list.yaml";
  { std::ofstream(p) << "%YAML:1.0\n- 1\n- 2\n"; }
  Result<StereoCalibration> c = Error{"not run"};
  ASSERT_NO_THROW(c = loadOrbSlamSettings(p));
  EXPECT_FALSE(c.ok());
}

TEST(OrbSlamSettings, EmptyFilesDirectoriesAndAPrincipalPointOutsideTheImageAreNamed) {
  // ("(buf)" for an empty file, "does not exist" for a directory, cx far outside accepted)
  TempDir dir;
  const std::string empty = dir.path() + "/empty.yaml";
  { std::ofstream{empty}; }
  auto e = loadOrbSlamSettings(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_TRUE(contains(e.message(), "is empty")) << e.message();
  auto d = loadOrbSlamSettings(dir.path());
  ASSERT_FALSE(d.ok());
  EXPECT_TRUE(contains(d.message(), "is a directory")) << d.message();
  auto cx = fromText("%YAML:1.0\nCamera.fx: 350.0\nCamera.fy: 350.0\nCamera.cx: 5000.0\nCamera.cy: 187.5\n"
                     "Camera.width: 672\nCamera.height: 376\nCamera.bf: 42.0\n");
  ASSERT_FALSE(cx.ok());
  EXPECT_TRUE(contains(cx.message(), "outside the 672x376 image")) << cx.message();
}

TEST(OrbSlamSettings, EveryShippedYamlLoads) {
  const std::string dir = std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const std::string p = e.path().string();
    auto c = loadOrbSlamSettings(p);
    ASSERT_TRUE(c.ok()) << p << ": " << c.message();
    EXPECT_GT(c->left.width, 0) << p;
    auto r = StereoRectifier::create(*c);
    ASSERT_TRUE(r.ok()) << p << ": " << r.message();
    EXPECT_TRUE(r->rig().check().ok()) << p;
    EXPECT_GT(r->rig().baseline, 0.05) << p;
    EXPECT_LT(r->rig().baseline, 0.6) << p;
    if (!c->rectified) {
      const test::RectificationErrors err = test::rectificationErrors(*c, *r);
      EXPECT_GT(err.used, 50) << p;
      EXPECT_LT(err.max_row, 0.05) << p;
      EXPECT_LT(err.max_disparity, 0.05) << p;
    }
    auto rig = rigFromSettings(p);
    ASSERT_TRUE(rig.ok()) << rig.message();
  }
  EXPECT_GE(n, 7);
}

TEST(OrbSlamSettings, KittiValues) {
  const std::string base = std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/";
  auto a = rigFromSettings(base + "KITTI00-02.yaml");
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_DOUBLE_EQ(a->fx, 718.856);
  EXPECT_DOUBLE_EQ(a->cx, 607.1928);
  EXPECT_DOUBLE_EQ(a->cy, 185.2157);
  EXPECT_NEAR(a->bf(), 386.1448, 1e-9);
  EXPECT_EQ(a->width, 1241);
  EXPECT_EQ(a->height, 376);
  auto b = rigFromSettings(base + "KITTI03.yaml");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->width, 1242);
  EXPECT_NEAR(b->bf(), 387.5744, 1e-9);
  auto c = rigFromSettings(base + "KITTI04-12.yaml");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->height, 370);
  EXPECT_DOUBLE_EQ(c->fx, 707.0912);
  auto d = rigFromSettings(base + "dev_sequences.yaml");
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d->fx, 350);
  EXPECT_NEAR(d->baseline, 0.12, 1e-12);
  EXPECT_EQ(d->width, 672);
}

TEST(OrbSlamSettings, EurocStereoTransform) {
  auto c = loadOrbSlamSettings(std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/EuRoC.yaml");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->rectified);
  EXPECT_DOUBLE_EQ(c->left.fx, 458.654);
  EXPECT_DOUBLE_EQ(c->right.cy, 255.238);
  ASSERT_EQ(c->right.dist.size(), 4u);
  EXPECT_DOUBLE_EQ(c->right.dist[3], -3.55590700e-05);
  EXPECT_NEAR(c->baseline(), 0.11008, 1e-4);
}

TEST(OrbSlamSettings, ReportsEveryBadKey) {
  auto c = fromText("%YAML:1.0\nCamera.fx: 100.0\nCamera.cx: abc\nCamera.width: 64\n");
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(contains(c.message(), "mem.yaml")) << c.message();
  EXPECT_TRUE(contains(c.message(), "Camera.fy: missing")) << c.message();
  EXPECT_TRUE(contains(c.message(), "Camera.cx: not a number")) << c.message();
  EXPECT_TRUE(contains(c.message(), "Camera.cy: missing")) << c.message();
  EXPECT_TRUE(contains(c.message(), "Camera.width/Camera.height")) << c.message();
  EXPECT_TRUE(contains(c.message(), "baseline")) << c.message();

  auto fish = fromText("%YAML:1.0\nCamera.type: \"KannalaBrandt8\"\nCamera.fx: 1.0\n");
  ASSERT_FALSE(fish.ok());
  EXPECT_TRUE(contains(fish.message(), "KannalaBrandt8")) << fish.message();

  auto neg = fromText("%YAML:1.0\nCamera.fx: 100.0\nCamera.fy: 100.0\nCamera.cx: 50\nCamera.cy: 40\nCamera.bf: -5\n");
  ASSERT_FALSE(neg.ok());
  EXPECT_TRUE(contains(neg.message(), "baseline must be positive")) << neg.message();

  auto rot = fromText(
      "%YAML:1.0\nCamera1.fx: 100.0\nCamera1.fy: 100.0\nCamera1.cx: 50\nCamera1.cy: 40\n"
      "Camera2.fx: 100.0\nCamera2.fy: 100.0\nCamera2.cx: 50\nCamera2.cy: 40\n"
      "Stereo.T_c1_c2: !!opencv-matrix\n  rows: 4\n  cols: 4\n  dt: d\n"
      "  data: [1.0, 0.5, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n");
  ASSERT_FALSE(rot.ok());
  EXPECT_TRUE(contains(rot.message(), "not orthonormal")) << rot.message();

  auto missing = loadOrbSlamSettings("/nonexistent/x.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(contains(missing.message(), "/nonexistent/x.yaml"));

  TempDir d;
  const std::string broken = d.write("broken.yaml", "%YAML:1.0\nCamera.fx: [1, 2\n  : :\n");
  auto b = loadOrbSlamSettings(broken);
  ASSERT_FALSE(b.ok());
  EXPECT_TRUE(contains(b.message(), "broken.yaml")) << b.message();
}

TEST(OrbSlamSettings, Orbslam3RectifiedAndDistortedParallel) {
  auto v3 = fromText("%YAML:1.0\nCamera1.fx: 100.0\nCamera1.fy: 101.0\nCamera1.cx: 50\nCamera1.cy: 40\n"
                     "Camera.width: 100\nCamera.height: 80\nStereo.b: 0.25\n");
  ASSERT_TRUE(v3.ok()) << v3.message();
  EXPECT_TRUE(v3->rectified);
  EXPECT_DOUBLE_EQ(v3->baseline(), 0.25);
  EXPECT_DOUBLE_EQ(v3->left.fy, 101.0);

  auto dist = fromText("%YAML:1.0\nCamera.fx: 100.0\nCamera.fy: 100.0\nCamera.cx: 50\nCamera.cy: 40\n"
                       "Camera.k1: -0.1\nCamera.k2: 0.01\nCamera.p1: 0\nCamera.p2: 0\n"
                       "Camera.width: 100\nCamera.height: 80\nCamera.b: 0.1\n");
  ASSERT_TRUE(dist.ok()) << dist.message();
  EXPECT_FALSE(dist->rectified);  // undistorted by the rectifier
  auto r = StereoRectifier::create(*dist);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_NEAR(r->rig().baseline, 0.1, 1e-12);
}

// ORB-SLAM2 stereo_euroc style: explicit LEFT/RIGHT K, D, R, P.
TEST(OrbSlamSettings, Orbslam2ExplicitRectification) {
  // Build R1/R2/P from a known calibration, write them out, read them back.
  StereoCalibration truth;
  truth.left = {752, 480, 458.654, 457.296, 367.215, 248.375, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0}};
  truth.right = {752, 480, 457.587, 456.134, 379.999, 255.238, {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05, 0}};
  truth.T_left_right.linear() = (Eigen::AngleAxisd(0.014, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  truth.T_left_right.translation() = Eigen::Vector3d(0.110, -0.0002, 0.0009);
  auto tr = StereoRectifier::create(truth);
  ASSERT_TRUE(tr.ok()) << tr.message();
  auto mat = [](const cv::Mat& m) {
    std::ostringstream ss;
    ss.precision(17);
    ss << "!!opencv-matrix\n  rows: " << m.rows << "\n  cols: " << m.cols << "\n  dt: d\n  data: [";
    for (int i = 0; i < m.rows * m.cols; ++i) ss << (i ? ", " : "") << m.at<double>(i / m.cols, i % m.cols);
    ss << "]\n";
    return ss.str();
  };
  auto K = [](const CameraIntrinsics& c) { return cv::Mat((cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1)); };
  std::string y = "%YAML:1.0\nCamera.bf: 50.0\n";
  y += "LEFT.height: 480\nLEFT.width: 752\nLEFT.D: " + mat(cv::Mat(truth.left.dist).t()) + "LEFT.K: " + mat(K(truth.left)) +
       "LEFT.R: " + mat(tr->leftR()) + "LEFT.P: " + mat(tr->leftP());
  y += "RIGHT.height: 480\nRIGHT.width: 752\nRIGHT.D: " + mat(cv::Mat(truth.right.dist).t()) + "RIGHT.K: " +
       mat(K(truth.right)) + "RIGHT.R: " + mat(tr->rightR()) + "RIGHT.P: " + mat(tr->rightP());
  auto c = fromText(y);
  ASSERT_TRUE(c.ok()) << c.message() << "\n" << y;
  EXPECT_FALSE(c->rectified);
  EXPECT_TRUE(c->T_left_right.isApprox(truth.T_left_right, 1e-9));
  EXPECT_DOUBLE_EQ(c->right.cx, 379.999);
  ASSERT_EQ(c->left.dist.size(), 5u);
  EXPECT_EQ(c->left.width, 752);
}

}  // namespace
}  // namespace dymslam

namespace dymslam {

TEST(SettingsWithoutCamera, KittiFallsBackToCalibTxt) {
  // A settings file with only module parameters must not replace calib.txt.
  const std::string path = test::uniqueTempDir("dymslam_settings") + "/module_only_settings.yaml";
  {
    std::ofstream f(path);
    f << "%YAML:1.0\nSystem.local_mapping: 0\n";
  }
  SequenceOptions opts;
  opts.settings_path = path;
  auto seq = openSequence(std::string(DYMSLAM_SOURCE_DIR) + "/Examples/data/corridor_short", opts);
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_DOUBLE_EQ((*seq)->rig().fx, 350.0);
  EXPECT_NEAR((*seq)->rig().baseline, 0.12, 1e-9);
}

}  // namespace dymslam
