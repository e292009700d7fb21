#include "dymslam/output/run_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/temp_dir.h"
#include "dymslam/core/atomic_file.h"

namespace dymslam {
namespace {

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class RunWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::uniqueTempDir("dymslam_run_writer_test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RunWriterTest, TrajectoriesAreFlushedPerFrameAndKittiHasOneLinePerInputFrame) {
  auto w = RunWriter::create(dir_);
  ASSERT_TRUE(w.ok()) << w.message();
  SE3 T = SE3::Identity();
  T.translation() << 1, 2, 3;
  ASSERT_TRUE((*w)->writeCameraPose(0, 0.0, SE3::Identity(), true));
  ASSERT_TRUE((*w)->writeCameraPose(1, 0.1, T, true));
  // Visible on disk before the writer is closed (flushed per line).
  EXPECT_EQ(lines(dir_ + "/camera_tum.txt").size(), 2u);
  ASSERT_TRUE((*w)->writeCameraPose(2, 0.2, SE3::Identity(), false));  // no estimate
  EXPECT_EQ(lines(dir_ + "/camera_tum.txt").size(), 2u);
  const auto kitti = lines(dir_ + "/camera_kitti.txt");
  ASSERT_EQ(kitti.size(), 3u);
  EXPECT_EQ(kitti[2], kitti[1]);  // the last estimate repeated
  std::istringstream tum(lines(dir_ + "/camera_tum.txt")[1]);
  double t, x, y, z;
  tum >> t >> x >> y >> z;
  EXPECT_DOUBLE_EQ(t, 0.1);
  EXPECT_DOUBLE_EQ(x, 1);
  EXPECT_DOUBLE_EQ(z, 3);
}

TEST_F(RunWriterTest, ObjectTrajectoriesGetTheirOwnDirectory) {
  auto w = RunWriter::create(dir_);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->writeObjectPose(3, 0.5, SE3::Identity()));
  ASSERT_TRUE((*w)->writeObjectPose(3, 0.6, SE3::Identity()));
  EXPECT_EQ(lines(dir_ + "/objects/3/trajectory_tum.txt").size(), 2u);
  EXPECT_FALSE((*w)->writeObjectPose(0, 0.5, SE3::Identity()));
}

// velocity.txt and prediction.txt: a line / two lines per trajectory line, same times, written
// (flushed) with it from the poses up to it: NaN until 3 poses are in the window.
TEST_F(RunWriterTest, ObjectVelocityAndPredictionPerPose) {
  auto w = RunWriter::create(dir_);
  ASSERT_TRUE(w.ok());
  ObjectVelocityParams vp;
  vp.window_s = 0.25;
  (*w)->setVelocityParams(vp);
  const double hz = 10.0;
  for (int i = 0; i < 8; ++i) {
    SE3 T = SE3::Identity();
    T.translation() << 2.0 * i / hz, 1.0, 5.0;  // 2 m/s along x
    ASSERT_TRUE((*w)->writeObjectPose(4, 3.0 + i / hz, T));
  }
  const auto traj = lines(dir_ + "/objects/4/trajectory_tum.txt");
  const auto vel = lines(dir_ + "/objects/4/velocity.txt");
  const auto pred = lines(dir_ + "/objects/4/prediction.txt");
  ASSERT_EQ(traj.size(), 8u);
  ASSERT_EQ(vel.size(), 8u);
  ASSERT_EQ(pred.size(), 16u);
  for (std::size_t i = 0; i < 8; ++i) {
    std::istringstream tl(traj[i]), vl(vel[i]);
    double tt, tv, vx, vy, vz, wx, wy, wz, sv, sw;
    tl >> tt;
    vl >> tv;
    EXPECT_EQ(traj[i].substr(0, traj[i].find(' ')), vel[i].substr(0, vel[i].find(' ')));  // the same time text
    if (i < 2) {
      EXPECT_NE(vel[i].find("nan"), std::string::npos) << vel[i];
      EXPECT_NE(pred[2 * i].find("nan"), std::string::npos) << pred[2 * i];
      continue;
    }
    ASSERT_TRUE(vl >> vx >> vy >> vz >> wx >> wy >> wz >> sv >> sw) << vel[i];
    EXPECT_NEAR(vx, 2.0, 1e-6) << i;
    EXPECT_NEAR(vy, 0.0, 1e-6) << i;
    EXPECT_NEAR(wz, 0.0, 1e-6) << i;
    EXPECT_NEAR(sv, 0.0, 1e-6) << i;
    for (int k = 0; k < 2; ++k) {
      std::istringstream pl(pred[2 * i + k]);
      double t, ahead, x, y, z;
      ASSERT_TRUE(pl >> t >> ahead >> x >> y >> z) << pred[2 * i + k];
      EXPECT_DOUBLE_EQ(t, tt);
      EXPECT_DOUBLE_EQ(ahead, k == 0 ? 0.5 : 1.0);
      EXPECT_NEAR(x, 2.0 * i / hz + 2.0 * ahead, 1e-6);
      EXPECT_NEAR(z, 5.0, 1e-6);
    }
  }
}

TEST_F(RunWriterTest, FeatureLabelsGetALineEachFlushedPerFrame) {
  auto w = RunWriter::create(dir_);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->writeFeatureLabels(4, {{17, 10.5f, 20.25f, 3.5f, 2}, {-1, 1.f, 2.f, -1.f, -1}}));
  ASSERT_TRUE((*w)->writeFeatureLabels(5, {}));  // a frame without features adds nothing
  ASSERT_TRUE((*w)->writeFeatureLabels(6, {{18, 0.f, 0.f, 8.f, 0}}));
  const auto l = lines(dir_ + "/feature_labels.txt");  // before the writer is closed
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0][0], '#');
  std::istringstream first(l[1]);
  long frame, track;
  double u, v, disparity;
  int label;
  first >> frame >> track >> u >> v >> disparity >> label;
  EXPECT_EQ(frame, 4);
  EXPECT_EQ(track, 17);
  EXPECT_DOUBLE_EQ(u, 10.5);
  EXPECT_DOUBLE_EQ(v, 20.25);
  EXPECT_DOUBLE_EQ(disparity, 3.5);
  EXPECT_EQ(label, 2);
  EXPECT_EQ(l[2], "4 -1 1.00 2.00 -1.00 -1");
  EXPECT_EQ(l[3].substr(0, 5), "6 18 ");
}

TEST_F(RunWriterTest, OutputsOfAnEarlierRunAreRemovedAndOtherFilesKept) {
  namespace fs = std::filesystem;
  {
    auto w = RunWriter::create(dir_);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->writeObjectPose(2, 0.5, SE3::Identity()));
    ASSERT_TRUE((*w)->writeObjectPose(5, 0.5, SE3::Identity()));
  }
  fs::create_directories(dir_ + "/masks");
  std::ofstream(dir_ + "/masks/000007.png") << "x";
  std::ofstream(dir_ + "/masks/notes.txt") << "mine";
  std::ofstream(dir_ + "/objects/5/model.ply") << "x";
  std::ofstream(dir_ + "/objects/5/mine.txt") << "mine";
  std::ofstream(dir_ + "/static_map.ply") << "x";
  std::ofstream(dir_ + "/feature_labels.txt") << "x";
  std::ofstream(dir_ + "/README.txt") << "mine";
  int removed = -1;
  auto w = RunWriter::create(dir_, &removed);
  ASSERT_TRUE(w.ok());
  // 2 trajectories, velocities and predictions, a model, a mask, the static map, the feature labels
  EXPECT_EQ(removed, 10);
  EXPECT_FALSE(fs::exists(dir_ + "/objects/2"));
  for (const char* f : {"trajectory_tum.txt", "velocity.txt", "prediction.txt", "model.ply"})
    EXPECT_FALSE(fs::exists(dir_ + "/objects/5/" + f)) << f;
  EXPECT_FALSE(fs::exists(dir_ + "/masks/000007.png"));
  EXPECT_FALSE(fs::exists(dir_ + "/static_map.ply"));
  EXPECT_TRUE(fs::exists(dir_ + "/objects/5/mine.txt"));
  EXPECT_TRUE(fs::exists(dir_ + "/masks/notes.txt"));
  EXPECT_TRUE(fs::exists(dir_ + "/README.txt"));
  EXPECT_TRUE(fs::exists(dir_ + "/camera_tum.txt"));
}

TEST_F(RunWriterTest, TimingAndSummaryJson) {
  auto w = RunWriter::create(dir_);
  ASSERT_TRUE(w.ok());
  Profiler p;
  p.record("track", 10);
  p.record("track", 20);
  RunSummary s;
  s.frames_processed = 4;
  s.frames_dropped = 1;
  s.wall_s = 2;
  s.tracking_losses = 2;
  ASSERT_TRUE((*w)->writeTiming(p, s));
  ASSERT_TRUE((*w)->writeSummary(s));
  auto j = nlohmann::json::parse(*readFile(dir_ + "/timing.json"));
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 2.0);
  EXPECT_EQ(j["frames_dropped"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(j["stages"]["track"]["median_ms"].get<double>(), 15.0);
  EXPECT_EQ(j["stages"]["track"]["count"].get<int>(), 2);
  auto k = nlohmann::json::parse(*readFile(dir_ + "/summary.json"));
  EXPECT_EQ(k["tracking_losses"].get<int>(), 2);
}

TEST(RunWriterErrors, UnwritableDirectoryIsAnError) {
  auto w = RunWriter::create("/proc/no/such/dir");
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.message().find("/proc/no/such/dir"), std::string::npos);
}

}  // namespace
}  // namespace dymslam
