#include "dymslam/io/sequence.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "common/shared_data.h"
#include <opencv2/imgcodecs.hpp>

#include "io_test_util.h"

namespace dymslam {
namespace {

using test::contains;
using test::TempDir;

const std::string kCorridor = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";

TEST(Sequence, ATimesTxtThatIsADirectoryIsNamed) {
  // (it was taken for a missing times.txt: 10 Hz assumed with a warning)
  TempDir dir;
  const std::filesystem::path seq = std::filesystem::path(dir.path()) / "seq";
  std::filesystem::copy(std::string(DYMSLAM_SOURCE_DIR) + "/Examples/data/corridor_short", seq,
                        std::filesystem::copy_options::recursive);
  std::filesystem::remove(seq / "times.txt");
  std::filesystem::create_directory(seq / "times.txt");
  auto s = openSequence(seq.string(), {});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(contains(s.message(), "times.txt is a directory")) << s.message();
}

TEST(Sequence, DevCorridor) {
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(kCorridor), "no " << kCorridor);
  auto seq = openSequence(kCorridor, {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  const StereoSequence& s = **seq;
  EXPECT_EQ(s.format(), "kitti");
  EXPECT_EQ(s.size(), 150u);
  EXPECT_DOUBLE_EQ(s.rig().fx, 350);
  EXPECT_DOUBLE_EQ(s.rig().cx, 335.5);
  EXPECT_DOUBLE_EQ(s.rig().cy, 187.5);
  EXPECT_NEAR(s.rig().baseline, 0.12, 1e-12);
  EXPECT_EQ(s.rig().width, 672);
  EXPECT_EQ(s.rig().height, 376);
  EXPECT_DOUBLE_EQ(s.timestamp(0), 0.0);
  EXPECT_NEAR(s.timestamp(1), 1.0 / 15, 1e-6);
  EXPECT_NEAR(s.timestamp(149), 149.0 / 15, 1e-5);
  EXPECT_EQ(s.frameName(0), "000000");
  auto f = s.load(0);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->left.size(), cv::Size(672, 376));
  EXPECT_EQ(f->left.type(), CV_8UC3);
  EXPECT_EQ(f->right.type(), CV_8UC3);
  EXPECT_EQ(f->index, 0u);
  EXPECT_FALSE(s.load(150).ok());

  SequenceOptions gray;
  gray.gray = true;  // only colour on disk: converted
  auto g = openSequence(kCorridor, gray);
  ASSERT_TRUE(g.ok()) << g.message();
  auto gf = (*g)->load(3);
  ASSERT_TRUE(gf.ok()) << gf.message();
  EXPECT_EQ(gf->left.type(), CV_8UC1);

  SequenceOptions yaml;
  yaml.settings_path = std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/dev_sequences.yaml";
  auto y = openSequence(kCorridor, yaml);
  ASSERT_TRUE(y.ok()) << y.message();
  EXPECT_DOUBLE_EQ((*y)->rig().fx, 350);
  EXPECT_NEAR((*y)->rig().baseline, 0.12, 1e-12);

  yaml.settings_path = std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/KITTI00-02.yaml";
  auto wrong = openSequence(kCorridor, yaml);
  ASSERT_FALSE(wrong.ok());
  EXPECT_TRUE(contains(wrong.message(), "KITTI00-02.yaml")) << wrong.message();
}

TEST(Sequence, DevTurntable) {
  const std::string dir = std::string(DYMSLAM_SHARED_DATA) + "/dev_turntable";
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(dir), "no " << dir);
  auto seq = openSequence(dir, {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_EQ((*seq)->size(), 90u);
  EXPECT_NEAR((*seq)->rig().bf(), 42.0, 1e-9);
  auto f = (*seq)->load(89);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->left.type(), CV_8UC3);
}

// KITTI 2015 scene-flow folder: calib_cam_to_cam.txt with P_rect_02/P_rect_03.
TEST(Sequence, Kitti2015CamToCam) {
  const std::string dir = std::string(DYMSLAM_SHARED_DATA) + "/real/kitti2015_000010";
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(dir), "no " << dir);
  auto seq = openSequence(dir, {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_EQ((*seq)->size(), 2u);
  EXPECT_NEAR((*seq)->rig().fx, 721.5, 1.0);
  EXPECT_NEAR((*seq)->rig().baseline, 0.54, 0.01);
  auto f = (*seq)->load(1);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->left.cols, (*seq)->rig().width);
}

const char* kCalib =
    "P0: 100 0 31.5 0 0 100 23.5 0 0 0 1 0\n"
    "P1: 100 0 31.5 -10 0 100 23.5 0 0 0 1 0\n"
    "P2: 100 0 31.5 0 0 100 23.5 0 0 0 1 0\n"
    "P3: 100 0 31.5 -10 0 100 23.5 0 0 0 1 0\n";

// A 3-frame colour KITTI-style sequence of 64x48 images.
void writeKitti(const TempDir& d, const std::string& ext = ".png", int n = 3) {
  d.write("calib.txt", kCalib);
  std::string times;
  cv::Mat img(48, 64, CV_8UC3);
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d", i);
    cv::randu(img, 0, 255);
    std::filesystem::create_directories(d / "image_2");
    std::filesystem::create_directories(d / "image_3");
    cv::imwrite(d / ("image_2/" + std::string(name) + ext), img);
    cv::imwrite(d / ("image_3/" + std::string(name) + ext), img);
    times += std::to_string(0.1 * i + 0.05) + "\n";
  }
  d.write("times.txt", times);
}

TEST(Sequence, SyntheticKitti) {
  TempDir d;
  writeKitti(d);
  auto seq = openSequence(d.path(), {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_EQ((*seq)->size(), 3u);
  EXPECT_NEAR((*seq)->timestamp(2), 0.25, 1e-9);
  EXPECT_NEAR((*seq)->rig().baseline, 0.1, 1e-12);
  EXPECT_EQ((*seq)->rig().width, 64);
  auto f = (*seq)->load(2);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->left.type(), CV_8UC3);
  EXPECT_EQ(f->index, 2u);
  EXPECT_DOUBLE_EQ(f->timestamp, (*seq)->timestamp(2));

  // Without times.txt: frame / 10.
  std::filesystem::remove(d / "times.txt");
  auto nt = openSequence(d.path(), {});
  ASSERT_TRUE(nt.ok()) << nt.message();
  EXPECT_DOUBLE_EQ((*nt)->timestamp(2), 0.2);

  // Gray directories preferred when asked for.
  cv::Mat g(48, 64, CV_8UC1, cv::Scalar(9));
  std::filesystem::create_directories(d / "image_0");
  std::filesystem::create_directories(d / "image_1");
  for (int i = 0; i < 2; ++i) {
    cv::imwrite(d / ("image_0/00000" + std::to_string(i) + ".png"), g);
    cv::imwrite(d / ("image_1/00000" + std::to_string(i) + ".png"), g);
  }
  SequenceOptions gray;
  gray.gray = true;
  auto gs = openSequence(d.path(), gray);
  ASSERT_TRUE(gs.ok()) << gs.message();
  EXPECT_EQ((*gs)->size(), 2u);
  auto gf = (*gs)->load(1);
  ASSERT_TRUE(gf.ok()) << gf.message();
  EXPECT_EQ(gf->left.type(), CV_8UC1);
  EXPECT_EQ(gf->left.at<uchar>(0, 0), 9);
  auto cs = openSequence(d.path(), {});  // colour still preferred by default
  ASSERT_TRUE(cs.ok());
  EXPECT_EQ((*cs)->size(), 3u);
}

TEST(Sequence, BrokenKittiInputs) {
  {
    TempDir d;
    writeKitti(d);
    std::filesystem::remove(d / "calib.txt");
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "calib.txt")) << s.message();
  }
  {
    TempDir d;
    writeKitti(d);
    d.write("calib.txt", "P0: 100 0 31.5 0 0 100 23.5 0 0 0 1 0\nP1: 1 2 3\nP2: x\n");
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "calib.txt: line 2")) << s.message();
  }
  {
    TempDir d;
    writeKitti(d);
    std::filesystem::remove(d / "image_3/000002.png");
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "counts differ")) << s.message();
  }
  {
    TempDir d;
    writeKitti(d);
    d.write("times.txt", "0.0\n0.1\n0.1\n");
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "times.txt: line 3")) << s.message();
  }
  {
    TempDir d;
    writeKitti(d);
    d.write("times.txt", "0.0\n0.1\n");
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "2 timestamps but there are 3 frames")) << s.message();
  }
  {
    TempDir d;
    std::filesystem::create_directories(d / "image_2");
    std::filesystem::create_directories(d / "image_3");
    d.write("calib.txt", kCalib);
    auto s = openSequence(d.path(), {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "zero frames")) << s.message();
  }
  {
    TempDir d;
    auto s = openSequence(d / "nope", {});
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), "does not exist")) << s.message();
    auto u = openSequence(d.path(), {});
    ASSERT_FALSE(u.ok());
    EXPECT_TRUE(contains(u.message(), "unknown sequence layout")) << u.message();
  }
}

TEST(Sequence, CorruptAndMissizedImagesFailAtLoad) {
  TempDir d;
  writeKitti(d, ".jpg", 4);
  // Garbage instead of a JPEG.
  d.write("image_2/000001.jpg", "this is not a jpeg at all");
  // A truncated JPEG (header intact, data cut).
  {
    const std::string bytes = test::readAll(d / "image_3/000002.jpg");
    ASSERT_GT(bytes.size(), 100u);
    d.write("image_3/000002.jpg", bytes.substr(0, bytes.size() / 2));
  }
  // Wrong size.
  cv::imwrite(d / "image_2/000003.jpg", cv::Mat(40, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(d / "image_3/000003.jpg", cv::Mat(40, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto seq = openSequence(d.path(), {});
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_TRUE((*seq)->load(0).ok());

  auto f1 = (*seq)->load(1);
  ASSERT_FALSE(f1.ok());
  EXPECT_TRUE(contains(f1.message(), "image_2/000001.jpg")) << f1.message();
  EXPECT_TRUE(contains(f1.message(), "corrupt")) << f1.message();

  auto f2 = (*seq)->load(2);
  ASSERT_FALSE(f2.ok());
  EXPECT_TRUE(contains(f2.message(), "image_3/000002.jpg")) << f2.message();

  auto f3 = (*seq)->load(3);
  ASSERT_FALSE(f3.ok());
  EXPECT_TRUE(contains(f3.message(), "image_2/000003.jpg")) << f3.message();
  EXPECT_TRUE(contains(f3.message(), "64x40 differs from the calibration's 64x48")) << f3.message();

  // Left/right sizes differ.
  cv::imwrite(d / "image_3/000003.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto f4 = (*seq)->load(3);
  ASSERT_FALSE(f4.ok());
  EXPECT_TRUE(contains(f4.message(), "left/right sizes differ")) << f4.message();
}

TEST(Sequence, SettingsOverrideCalib) {
  TempDir d;
  writeKitti(d);
  const std::string yaml = d.write("s.yaml",
                                   "%YAML:1.0\nCamera.fx: 120.0\nCamera.fy: 120.0\nCamera.cx: 32.0\n"
                                   "Camera.cy: 24.0\nCamera.width: 64\nCamera.height: 48\nCamera.bf: 24.0\n");
  SequenceOptions o;
  o.settings_path = yaml;
  auto s = openSequence(d.path(), o);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_DOUBLE_EQ((*s)->rig().fx, 120);
  EXPECT_DOUBLE_EQ((*s)->rig().baseline, 0.2);
  // calib.txt is not needed with a settings file.
  std::filesystem::remove(d / "calib.txt");
  EXPECT_TRUE(openSequence(d.path(), o).ok());

  d.write("s.yaml", "%YAML:1.0\nCamera.fx: 120.0\nCamera.fy: 120.0\nCamera.cx: 32.0\n"
                    "Camera.cy: 24.0\nCamera.width: 640\nCamera.height: 480\nCamera.bf: 24.0\n");
  auto bad = openSequence(d.path(), o);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.message(), "s.yaml")) << bad.message();
  EXPECT_TRUE(contains(bad.message(), "640x480")) << bad.message();

  auto rig = rigFromSettings(yaml, cv::Size(640, 480));
  ASSERT_TRUE(rig.ok()) << rig.message();
  EXPECT_EQ(rig->width, 640);
}

}  // namespace
}  // namespace dymslam
