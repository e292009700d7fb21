// End-to-end: dymslam_eval's dense metrics on dev_corridor with a static map and an object
// model synthesised from the ground-truth depth (so ghosts ≈ 0, consistent ≈ 1, model
// accuracy ≈ 1), and PLY read failures reported by the program.
#include <gtest/gtest.h>

#include "common/shared_data.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/ply_io.h"
#include "dymslam/trajectory/ground_truth.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

const std::string kGt = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
const std::string kProgram = std::string(DYMSLAM_BIN_DIR) + "/dymslam_eval";

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// P2 of calib.txt (the test's own reader).
Intrinsics readP2(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  Intrinsics k;
  while (std::getline(in, line)) {
    if (line.rfind("P2:", 0) != 0) continue;
    std::istringstream s(line.substr(3));
    double p[12];
    for (double& v : p) s >> v;
    k = {p[0], p[5], p[2], p[6]};
  }
  return k;
}

std::string png(const std::string& sub, int f) {
  char b[64];
  std::snprintf(b, sizeof(b), "/%s/%06d.png", sub.c_str(), f);
  return kGt + b;
}

ColoredCloud cloudOf(const std::vector<Eigen::Vector3d>& pts) {
  ColoredCloud c;
  for (const auto& p : pts) {
    c.xyz.push_back(p.cast<float>());
    c.rgb.push_back({128, 128, 128});
  }
  return c;
}

class EvalDenseProgram : public ::testing::Test {
 protected:
  void SetUp() override {
    DYMSLAM_SKIP_WITHOUT_DATA(!fs::exists(kGt + "/depth/000000.png"), "no " << kGt);
    ASSERT_TRUE(fs::exists(kProgram)) << kProgram;
    Result<SequenceGroundTruth> gt = loadSequenceGroundTruth(kGt);
    ASSERT_TRUE(gt.ok()) << gt.message();
    gt_ = std::move(*gt);
    K_ = readP2(kGt + "/calib.txt");
    ASSERT_GT(K_.fx, 0);
    std::string tmpl = (fs::temp_directory_path() / "dymslam_evaldense_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    run_ = dir_ + "/run";
    X_.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, -0.2).normalized()).toRotationMatrix();
    X_.translation() << -0.2, 0.4, 0.1;
    // Camera and object trajectories equal to the ground truth (object frame offset X).
    ASSERT_TRUE(writeTum(run_ + "/camera_tum.txt", gt_.camera).ok());
    for (const auto& [gid, obs] : gt_.objects) {
      Trajectory t;
      for (const auto& o : obs) t.push_back({o.t, o.T_world_object * X_});
      ASSERT_TRUE(writeTum(run_ + "/objects/" + std::to_string(gid + 10) + "/trajectory_tum.txt", t).ok());
    }
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Back-projects pixels (stride 3) with depth > 0 and mask == label of every 10th frame;
  // label 0: world points; label k: object k's points in its estimated frame (X^-1 p_gt).
  std::vector<Eigen::Vector3d> fromGtDepth(int label) {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t f = 0; f < gt_.camera.size(); f += 10) {
      SE3 T = gt_.camera[f].T;
      if (label > 0) {
        bool seen = false;
        for (const auto& o : gt_.objects.at(label))
          if (o.frame == static_cast<int>(f)) T = X_.inverse() * o.T_world_object.inverse() * T, seen = true;
        if (!seen) continue;
      }
      const cv::Mat d = cv::imread(png("depth", f), cv::IMREAD_UNCHANGED);
      const cv::Mat m = cv::imread(png("masks", f), cv::IMREAD_UNCHANGED);
      if (d.type() != CV_16U || m.type() != CV_8U) continue;
      for (int v = 0; v < d.rows; v += 3)
        for (int u = 0; u < d.cols; u += 3) {
          const double z = d.at<std::uint16_t>(v, u) / 1000.0;
          if (z <= 0 || m.at<std::uint8_t>(v, u) != label) continue;
          out.push_back(T * Eigen::Vector3d((u - K_.cx) / K_.fx * z, (v - K_.cy) / K_.fy * z, z));
        }
    }
    return out;
  }

  int runProgram(const std::string& args) {
    const std::string cmd = "'" + kProgram + "' " + args + " > '" + dir_ + "/stdout.txt' 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string output() {
    Result<std::string> t = readFile(dir_ + "/stdout.txt");
    return t.ok() ? *t : "";
  }
  nlohmann::json evaluate() {
    const std::string json = dir_ + "/m.json";
    EXPECT_EQ(runProgram("'" + kGt + "' '" + run_ + "' --json '" + json + "'"), 0) << output();
    Result<std::string> text = readFile(json);
    EXPECT_TRUE(text.ok());
    return text.ok() ? nlohmann::json::parse(*text) : nlohmann::json();
  }

  SequenceGroundTruth gt_;
  Intrinsics K_;
  std::string dir_, run_;
  SE3 X_ = SE3::Identity();
};

TEST_F(EvalDenseProgram, MapsFromGroundTruthDepthScoreNearPerfect) {
  const std::vector<Eigen::Vector3d> map = fromGtDepth(0), model = fromGtDepth(1);
  ASSERT_GT(map.size(), 10000u);
  ASSERT_GT(model.size(), 1000u);
  ASSERT_TRUE(writePly(run_ + "/static_map.ply", cloudOf(map)).ok());
  ASSERT_TRUE(writePly(run_ + "/objects/11/model.ply", cloudOf(model)).ok());
  const nlohmann::json j = evaluate();
  const auto& s = j["static_map"];
  ASSERT_TRUE(s.is_object()) << j.dump(1);
  EXPECT_EQ(s["points"].get<std::size_t>(), map.size());
  EXPECT_EQ(s["gt_frames"].get<int>(), 15);
  EXPECT_GT(s["evaluated"].get<double>(), 0.95 * map.size());
  EXPECT_LT(s["ghost_share"].get<double>(), 0.01);
  // Not 1: a point also counts where static structure hides it in another view.
  EXPECT_GT(s["consistent_share"].get<double>(), 0.95);

  const auto& o1 = j["objects"]["1"];
  EXPECT_EQ(o1["est_id"].get<int>(), 11);
  EXPECT_EQ(o1["model_points"].get<std::size_t>(), model.size());
  // The model has every 10th frame's pixels (stride 3), the GT samples every 5th frame's: the
  // frames in between add little new surface.
  EXPECT_GT(o1["model_completeness"].get<double>(), 0.8);
  EXPECT_GT(o1["model_accuracy"].get<double>(), 0.99);
  const auto& o2 = j["objects"]["2"];
  EXPECT_EQ(o2["est_id"].get<int>(), 12);
  EXPECT_TRUE(o2["model_points"].is_null());
  EXPECT_TRUE(o2["model_completeness"].is_null());
  EXPECT_NE(output().find("Static map"), std::string::npos) << output();
  EXPECT_NE(output().find("Object models"), std::string::npos) << output();

  // The same model 10 cm off along each GT object axis: accuracy and completeness collapse.
  std::vector<Eigen::Vector3d> shifted;
  for (const auto& p : model) shifted.push_back(X_.inverse() * (X_ * p + Eigen::Vector3d(0.1, 0.1, 0.1)));
  ASSERT_TRUE(writePly(run_ + "/objects/11/model.ply", cloudOf(shifted)).ok());
  const nlohmann::json k = evaluate();
  EXPECT_LT(k["objects"]["1"]["model_accuracy"].get<double>(), 0.3);
  EXPECT_LT(k["objects"]["1"]["model_completeness"].get<double>(), 0.3);
}

TEST_F(EvalDenseProgram, NoStaticMapGivesNull) {
  const nlohmann::json j = evaluate();
  EXPECT_TRUE(j["static_map"].is_null());
  EXPECT_TRUE(j["objects"]["1"]["model_points"].is_null());
  EXPECT_EQ(output().find("Static map"), std::string::npos);
}

TEST_F(EvalDenseProgram, UnreadablePlyIsReported) {
  ASSERT_TRUE(writeFileAtomic(run_ + "/static_map.ply", "ply\nformat ascii 1.0\nend_header\n").ok());
  EXPECT_NE(runProgram("'" + kGt + "' '" + run_ + "'"), 0);
  EXPECT_NE(output().find("static_map.ply"), std::string::npos) << output();
  fs::remove(run_ + "/static_map.ply");
  ASSERT_TRUE(writeFileAtomic(run_ + "/objects/11/model.ply", "garbage").ok());
  EXPECT_NE(runProgram("'" + kGt + "' '" + run_ + "'"), 0);
  EXPECT_NE(output().find("objects/11/model.ply"), std::string::npos) << output();
}

}  // namespace
}  // namespace dymslam
