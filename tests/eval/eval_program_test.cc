// End-to-end: the dymslam_eval program on dev_corridor's ground truth against
// itself and against perturbed copies with known errors.
#include <gtest/gtest.h>

#include "common/shared_data.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/lie.h"
#include "dymslam/eval/run_output.h"
#include "dymslam/trajectory/ground_truth.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

const std::string kGt = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
const std::string kProgram = std::string(DYMSLAM_BIN_DIR) + "/dymslam_eval";
const std::map<int, int> kIds = {{1, 7}, {2, 3}};  // GT id -> estimated id

struct Perturbation {
  Eigen::Vector3d camera_shift = Eigen::Vector3d::Zero();
  double obj1_noise = 0.0;            // +-d along object 1's x, alternating
  std::set<int> obj1_dropped_frames;  // frames without an object-1 estimate
  bool obj2_mask_odd_frames_dropped = false;
  bool masks = true, objects = true;
};

class EvalProgram : public ::testing::Test {
 protected:
  void SetUp() override {
    DYMSLAM_SKIP_WITHOUT_DATA(!fs::exists(kGt + "/poses.txt"), "no " << kGt);
    ASSERT_TRUE(fs::exists(kProgram)) << kProgram;
    Result<SequenceGroundTruth> gt = loadSequenceGroundTruth(kGt);
    ASSERT_TRUE(gt.ok()) << gt.message();
    gt_ = std::move(*gt);
    std::string tmpl = (fs::temp_directory_path() / "dymslam_evalrun_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  std::string writeRun(const Perturbation& p) {
    const std::string run = dir_ + "/run";
    fs::remove_all(run);
    Trajectory cam = gt_.camera;
    for (auto& s : cam) s.T.translation() += p.camera_shift;
    EXPECT_TRUE(writeTum(run + "/camera_tum.txt", cam).ok());
    if (p.objects) {
      for (const auto& [gid, obs] : gt_.objects) {
        Trajectory t;
        int k = 0;
        for (const auto& o : obs) {
          if (gid == 1 && p.obj1_dropped_frames.count(o.frame)) continue;
          SE3 N = SE3::Identity();
          if (gid == 1) N.translation().x() = (k++ % 2 ? p.obj1_noise : -p.obj1_noise);
          t.push_back({o.t, o.T_world_object * N * offset_});
        }
        EXPECT_TRUE(
            writeTum(run + "/objects/" + std::to_string(kIds.at(gid)) + "/trajectory_tum.txt", t).ok());
      }
    }
    if (p.masks) {
      EXPECT_TRUE(makeDirs(run + "/masks").ok());
      for (size_t f = 0; f < gt_.camera.size(); ++f) {
        cv::Mat m = cv::imread(maskPath(gt_.masks_dir, f), cv::IMREAD_UNCHANGED), out;
        m.convertTo(out, CV_16U);
        out.setTo(0, m == 255);
        out.setTo(7, m == 1);
        out.setTo((p.obj2_mask_odd_frames_dropped && f % 2) ? 0 : 3, m == 2);
        cv::imwrite(maskPath(run + "/masks", f), out);
      }
    }
    return run;
  }

  int runProgram(const std::string& args) {
    const std::string cmd = "'" + kProgram + "' " + args + " > '" + dir_ + "/stdout.txt' 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }

  nlohmann::json evaluate(const std::string& run) {
    const std::string json = dir_ + "/m.json";
    EXPECT_EQ(runProgram("'" + kGt + "' '" + run + "' --json '" + json + "' --plot '" + dir_ + "/p.png'"), 0)
        << output();
    Result<std::string> text = readFile(json);
    EXPECT_TRUE(text.ok());
    return text.ok() ? nlohmann::json::parse(*text) : nlohmann::json();
  }

  std::string output() {
    Result<std::string> t = readFile(dir_ + "/stdout.txt");
    return t.ok() ? *t : "";
  }

  SequenceGroundTruth gt_;
  std::string dir_;
  const SE3 offset_ = [] {
    SE3 X = SE3::Identity();
    X.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
    X.translation() << 0.1, -0.3, 0.2;
    return X;
  }();
};

TEST_F(EvalProgram, GroundTruthAgainstItselfIsZero) {
  const nlohmann::json j = evaluate(writeRun({}));
  const auto& c = j["camera"];
  for (const char* k : {"ate_rmse_m", "ate_rmse_unaligned_m", "rot_rmse_deg", "rpe_trans_rmse_m",
                        "rpe_rot_rmse_deg", "ate_percent_of_path"})
    EXPECT_NEAR(c[k].get<double>(), 0.0, 1e-5) << k;
  EXPECT_GT(c["path_length_m"].get<double>(), 1.0);
  EXPECT_TRUE(c["t_rel_percent"].is_null());  // path < 100 m
  EXPECT_EQ(c["gt_frames_without_estimate"].get<int>(), 0);
  for (const auto& [gid, eid] : kIds) {
    const auto& o = j["objects"][std::to_string(gid)];
    EXPECT_EQ(o["est_id"].get<int>(), eid);
    EXPECT_EQ(o["frames_visible"].get<int>(), static_cast<int>(gt_.objects.at(gid).size()));
    EXPECT_NEAR(o["tracked_fraction"].get<double>(), 1.0, 1e-12);
    EXPECT_NEAR(o["pos_rmse_m"].get<double>(), 0.0, 1e-5);
    EXPECT_NEAR(o["rot_rmse_deg"].get<double>(), 0.0, 1e-3);
    EXPECT_NEAR(o["motion_trans_rmse_m"].get<double>(), 0.0, 1e-5);
    EXPECT_NEAR(o["motion_rot_rmse_deg"].get<double>(), 0.0, 1e-3);
    EXPECT_NEAR(o["mask_iou_mean"].get<double>(), 1.0, 1e-12);
  }
  EXPECT_EQ(j["false_object_count"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(dir_ + "/p.png"));
  EXPECT_NE(output().find("ATE RMSE"), std::string::npos);
}

TEST_F(EvalProgram, PerturbedCopyGivesExpectedValues) {
  Perturbation p;
  p.camera_shift = Eigen::Vector3d(0.06, 0.0, -0.08);  // |shift| = 0.1 m
  p.obj1_noise = 0.03;
  p.obj1_dropped_frames = {20, 21, 22, 23, 24, 25, 26, 27, 28, 29};
  p.obj2_mask_odd_frames_dropped = true;
  const std::string run = writeRun(p);
  // A false object far away.
  ASSERT_TRUE(
      writeTum(run + "/objects/99/trajectory_tum.txt", {{0.0, SE3(Eigen::Translation3d(100, 0, 0))}}).ok());
  const nlohmann::json j = evaluate(run);
  const auto& c = j["camera"];
  EXPECT_NEAR(c["ate_rmse_unaligned_m"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(c["ate_rmse_m"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(c["rot_rmse_deg"].get<double>(), 0.0, 1e-3);
  EXPECT_NEAR(c["rpe_trans_rmse_m"].get<double>(), 0.0, 1e-6);

  // Object 1: tracked fraction over frames with >= 500 px, noise RMSE.
  const auto& obs1 = gt_.objects.at(1);
  int n500 = 0, tracked500 = 0, kept = 0;
  for (const auto& o : obs1) {
    if (o.visible_pixels >= 500) ++n500, tracked500 += !p.obj1_dropped_frames.count(o.frame);
    kept += !p.obj1_dropped_frames.count(o.frame);
  }
  const auto& o1 = j["objects"]["1"];
  EXPECT_NEAR(o1["tracked_fraction"].get<double>(), double(tracked500) / n500, 1e-12);
  // Alternating -d, +d over `kept` poses: mean m = -d (kept odd) or 0; RMSE = sqrt(d^2 - m^2).
  const double m = (kept % 2) ? -p.obj1_noise / kept : 0.0;
  EXPECT_NEAR(o1["pos_rmse_m"].get<double>(), std::sqrt(p.obj1_noise * p.obj1_noise - m * m), 1e-6);
  EXPECT_NEAR(o1["rot_rmse_deg"].get<double>(), 0.0, 1e-3);
  EXPECT_GT(o1["motion_trans_rmse_m"].get<double>(), 0.03);  // consecutive +-d flips
  EXPECT_NEAR(o1["mask_iou_mean"].get<double>(), 1.0, 1e-12);

  // Object 2: IoU 1 on even frames, 0 on odd ones (frames with scorable pixels).
  int even = 0, total = 0;
  for (const auto& o : gt_.objects.at(2)) {
    cv::Mat g = cv::imread(maskPath(gt_.masks_dir, o.frame), cv::IMREAD_UNCHANGED);
    if (cv::countNonZero(g == 2) == 0) continue;
    ++total;
    even += o.frame % 2 == 0;
  }
  const auto& o2 = j["objects"]["2"];
  EXPECT_EQ(o2["est_id"].get<int>(), 3);
  EXPECT_NEAR(o2["mask_iou_mean"].get<double>(), double(even) / total, 1e-12);
  EXPECT_NEAR(o2["pos_rmse_m"].get<double>(), 0.0, 1e-5);
  ASSERT_EQ(j["false_object_count"].get<int>(), 1);
  EXPECT_EQ(j["false_objects"][0].get<int>(), 99);
}

// velocity.txt / prediction.txt of the estimated objects (frame X off the true one): exact ones
// score ~0, ones with a known offset that offset.
TEST_F(EvalProgram, VelocityAndPredictionOfTheEstimatedOrigin) {
  const std::string run = writeRun({});
  const Eigen::Vector3d dv(0.3, 0.0, -0.4), dp(0.0, 0.15, 0.0);
  const double dw = 3.0 * M_PI / 180;  // rad/s on y
  int frames_with_twist = 0;
  for (const auto& [gid, obs] : gt_.objects) {
    const bool offset = gid == 2;
    std::map<int, SE3> est;  // frame -> T_est = T_gt X
    std::map<int, double> times;
    for (const auto& o : obs) est[o.frame] = o.T_world_object * offset_, times[o.frame] = o.t;
    std::string vel, pred;
    char line[256];
    for (const auto& o : obs) {
      // the estimated origin's velocity: central twist of the estimated poses
      if (est.count(o.frame - 1) && est.count(o.frame + 1)) {
        const Twist xi = se3Log(est[o.frame + 1] * est[o.frame - 1].inverse()) / (times[o.frame + 1] - times[o.frame - 1]);
        Eigen::Vector3d v = xi.tail<3>().cross(est[o.frame].translation()) + xi.head<3>();
        Eigen::Vector3d w = xi.tail<3>();
        if (offset) v += dv, w.y() += dw;
        std::snprintf(line, sizeof line, "%.9f %.12g %.12g %.12g %.12g %.12g %.12g 0.01 0.001\n", o.t, v.x(), v.y(),
                      v.z(), w.x(), w.y(), w.z());
        ++frames_with_twist;
      } else {
        std::snprintf(line, sizeof line, "%.9f nan nan nan nan nan nan nan nan\n", o.t);
      }
      vel += line;
      // where the estimated origin is 1 s (15 frames) later
      if (est.count(o.frame + 15)) {
        const Eigen::Vector3d q = est[o.frame + 15].translation() + (offset ? dp : Eigen::Vector3d::Zero());
        std::snprintf(line, sizeof line, "%.9f 1.0 %.12g %.12g %.12g\n", o.t, q.x(), q.y(), q.z());
        pred += line;
      }
    }
    const std::string d = run + "/objects/" + std::to_string(kIds.at(gid));
    ASSERT_TRUE(writeFileAtomic(d + "/velocity.txt", vel).ok());
    ASSERT_TRUE(writeFileAtomic(d + "/prediction.txt", pred).ok());
  }
  ASSERT_GT(frames_with_twist, 20);
  const nlohmann::json j = evaluate(run);
  const auto& o1 = j["objects"]["1"];
  const auto& o2 = j["objects"]["2"];
  EXPECT_GT(o1["velocity_frames"].get<int>(), 10);
  EXPECT_NEAR(o1["velocity_rmse_mps"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(o1["angular_velocity_rmse_dps"].get<double>(), 0.0, 1e-4);
  EXPECT_NEAR(o1["prediction_error_1s_m"].get<double>(), 0.0, 1e-6);
  EXPECT_TRUE(o1["prediction_error_0_5s_m"].is_null());  // no 0.5 s lines
  EXPECT_NEAR(o1["velocity_sigma_rms_mps"].get<double>(), std::sqrt(3.0) * 0.01, 1e-9);
  EXPECT_NEAR(o2["velocity_rmse_mps"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(o2["angular_velocity_rmse_dps"].get<double>(), 3.0, 1e-4);
  EXPECT_NEAR(o2["prediction_error_1s_m"].get<double>(), 0.15, 1e-6);
  EXPECT_GT(o2["prediction_frames_1s"].get<int>(), 0);
  EXPECT_NE(output().find("Velocity and prediction"), std::string::npos) << output();
  // a malformed line is an error naming the file
  ASSERT_TRUE(writeFileAtomic(run + "/objects/3/velocity.txt", "0.0 1 2\n").ok());
  EXPECT_NE(runProgram("'" + kGt + "' '" + run + "'"), 0);
  EXPECT_NE(output().find("objects/3/velocity.txt:1"), std::string::npos) << output();
}

TEST_F(EvalProgram, NoMasksNoObjectsGivesNulls) {
  Perturbation p;
  p.masks = false;
  p.objects = false;
  const nlohmann::json j = evaluate(writeRun(p));
  EXPECT_NEAR(j["camera"]["ate_rmse_m"].get<double>(), 0.0, 1e-5);
  const auto& o = j["objects"]["1"];
  EXPECT_TRUE(o["est_id"].is_null());
  EXPECT_TRUE(o["pos_rmse_m"].is_null());
  EXPECT_TRUE(o["mask_iou_mean"].is_null());
  EXPECT_NEAR(o["tracked_fraction"].get<double>(), 0.0, 1e-12);
  EXPECT_TRUE(o["velocity_rmse_mps"].is_null());
  EXPECT_TRUE(o["prediction_error_1s_m"].is_null());
}

TEST_F(EvalProgram, TrajectoryAssociationWithoutMasks) {
  Perturbation p;
  p.masks = false;
  const nlohmann::json j = evaluate(writeRun(p));
  for (const auto& [gid, eid] : kIds) {
    EXPECT_EQ(j["objects"][std::to_string(gid)]["est_id"].get<int>(), eid);
    EXPECT_TRUE(j["objects"][std::to_string(gid)]["mask_iou_mean"].is_null());
  }
}

TEST_F(EvalProgram, ErrorsExitNonZero) {
  const std::string run = writeRun({});
  fs::remove(run + "/camera_tum.txt");
  EXPECT_NE(runProgram("'" + kGt + "' '" + run + "'"), 0);
  EXPECT_NE(output().find("camera_tum.txt"), std::string::npos) << output();
  EXPECT_NE(runProgram("'" + dir_ + "/nope' '" + run + "'"), 0);
  EXPECT_NE(output().find("nope"), std::string::npos) << output();
  EXPECT_NE(runProgram(""), 0);
  EXPECT_EQ(runProgram("--help"), 0);
}

}  // namespace
}  // namespace dymslam
