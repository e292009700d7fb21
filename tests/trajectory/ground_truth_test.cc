#include "dymslam/trajectory/ground_truth.h"

#include <gtest/gtest.h>

#include "common/shared_data.h"

#include <cstdlib>
#include <filesystem>
#include <string>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/euroc.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

std::string tempDir() {
  std::string tmpl = (fs::temp_directory_path() / "dymslam_gt_XXXXXX").string();
  char* d = mkdtemp(tmpl.data());
  return d ? std::string(d) : std::string();
}

const char* kObjects =
    "# frame object_id r00 r01 r02 t0 r10 r11 r12 t1 r20 r21 r22 t2 visible_pixels\n"
    "1 2 1 0 0 0.5 0 1 0 0 0 0 1 3 100\n"
    "0 2 1 0 0 0.4 0 1 0 0 0 0 1 3 90\n"
    "0 1 0 -1 0 1 1 0 0 2 0 0 1 3 7\n";

TEST(Objects, ParsesTracksSortedWithTimes) {
  Result<ObjectTracks> r = parseObjects(kObjects, {0.0, 0.5}, "objects.txt");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), 2u);
  const auto& o2 = r->at(2);
  ASSERT_EQ(o2.size(), 2u);
  EXPECT_EQ(o2[0].frame, 0);
  EXPECT_EQ(o2[1].frame, 1);
  EXPECT_DOUBLE_EQ(o2[1].t, 0.5);
  EXPECT_EQ(o2[1].visible_pixels, 100);
  EXPECT_NEAR(o2[1].T_world_object.translation().x(), 0.5, 1e-12);
  const auto& o1 = r->at(1)[0];
  EXPECT_NEAR(o1.T_world_object.linear()(1, 0), 1.0, 1e-12);
  EXPECT_NEAR(o1.T_world_object.translation().y(), 2.0, 1e-12);
}

TEST(Objects, ErrorsNameTheLine) {
  Result<ObjectTracks> r = parseObjects("# h\n0 1 1 0 0 0 0 1 0 0 0 0 1 0\n", {0.0}, "objects.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("objects.txt:2"), std::string::npos) << r.message();
  Result<ObjectTracks> r2 = parseObjects("5 1 1 0 0 0 0 1 0 0 0 0 1 0 9\n", {0.0}, "o.txt");
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.message().find("o.txt:1"), std::string::npos) << r2.message();
}

TEST(SequenceGroundTruth, LoadsDirectory) {
  const std::string dir = tempDir();
  ASSERT_TRUE(
      writeFileAtomic(dir + "/poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1 0.2\n").ok());
  ASSERT_TRUE(writeFileAtomic(dir + "/times.txt", "0\n0.5\n").ok());
  ASSERT_TRUE(writeFileAtomic(dir + "/objects.txt", kObjects).ok());
  Result<SequenceGroundTruth> gt = loadSequenceGroundTruth(dir);
  ASSERT_TRUE(gt.ok()) << gt.message();
  EXPECT_EQ(gt->camera.size(), 2u);
  EXPECT_EQ(gt->objects.size(), 2u);
  EXPECT_TRUE(gt->masks_dir.empty());
  fs::remove(dir + "/poses.txt");
  Result<SequenceGroundTruth> bad = loadSequenceGroundTruth(dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("poses.txt"), std::string::npos);
  fs::remove_all(dir);
}

TEST(SequenceGroundTruth, DevCorridorIfPresent) {
  const std::string dir = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
  DYMSLAM_SKIP_WITHOUT_DATA(!fs::exists(dir + "/poses.txt"), "no " << dir);
  Result<SequenceGroundTruth> gt = loadSequenceGroundTruth(dir);
  ASSERT_TRUE(gt.ok()) << gt.message();
  EXPECT_EQ(gt->camera.size(), 150u);
  EXPECT_EQ(gt->objects.count(1), 1u);
  EXPECT_FALSE(gt->masks_dir.empty());
}

TEST(Euroc, TbsParsingIsTolerant) {
  const std::string yaml =
      "sensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [0.0, -1.0, 0.0, 0.1,\n"
      "         1.0, 0.0, 0.0, 0.2,\n   0.0,0.0,1.0,0.3,\n 0.0, 0.0, 0.0, 1.0]\nrate_hz: 20\n";
  Result<SE3> T = parseEurocTBS(yaml, "sensor.yaml");
  ASSERT_TRUE(T.ok()) << T.message();
  EXPECT_NEAR(T->linear()(0, 1), -1.0, 1e-12);
  EXPECT_NEAR(T->translation().z(), 0.3, 1e-12);
  EXPECT_FALSE(parseEurocTBS("T_BS:\n data: [1, 2, 3]\n", "s.yaml").ok());
  EXPECT_FALSE(parseEurocTBS("rate_hz: 20\n", "s.yaml").ok());
}

TEST(Euroc, CameraPosesRelativeToFirst) {
  const std::string dir = tempDir();
  // Body rotates 90 deg about z and moves 1 m along world x between samples.
  const std::string csv =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_x\n"
      "1403636579763555584,0,0,0,1,0,0,0,0\n"
      "1403636579813555456,1,0,0,0.70710678118,0,0,0.70710678118,0\n";
  ASSERT_TRUE(writeFileAtomic(dir + "/mav0/state_groundtruth_estimate0/data.csv", csv).ok());
  ASSERT_TRUE(writeFileAtomic(dir + "/mav0/cam0/sensor.yaml",
                              "T_BS:\n  data: [1,0,0,0, 0,1,0,0.5, 0,0,1,0, 0,0,0,1]\n")
                  .ok());
  ASSERT_TRUE(isEurocDir(dir));
  Result<Trajectory> r = loadEurocCameraGroundTruth(dir);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_NEAR(r->at(0).t, 1403636579.763555584, 1e-6);
  EXPECT_NEAR(r->at(1).t - r->at(0).t, 0.05, 1e-6);
  EXPECT_LT((r->at(0).T.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  // cam0 at body (0,0.5,0): world positions (0,0.5,0) then (1-0.5, 0, 0); relative to the
  // first camera (identity rotation) the second is at (0.5, -0.5, 0).
  EXPECT_NEAR((r->at(1).T.translation() - Eigen::Vector3d(0.5, -0.5, 0)).norm(), 0, 1e-9);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dymslam
