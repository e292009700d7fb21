// The dymslam_offline program: arguments, error messages, exit codes, outputs.
#include <gtest/gtest.h>

#include "common/shared_data.h"

#include "common/temp_dir.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

const std::string kBin = std::string(DYMSLAM_BIN_DIR) + "/dymslam_offline";
const std::string kSeq = std::string(DYMSLAM_SOURCE_DIR) + "/Examples/data/corridor_short";

struct Proc {
  int code;
  std::string out;
};

Proc run(const std::string& args) {
  const std::string cmd = kBin + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string tmp(const std::string& name) {
  // One unique directory per test process; names inside it tell the uses apart.
  static const std::string base = dymslam::test::uniqueTempDir("dymslam_cli_test");
  return base + "/" + name;
}

TEST(OfflineCliTest, HelpNamesTheOptions) {
  const Proc p = run("--help");
  EXPECT_EQ(p.code, 0);
  for (const char* opt : {"--sequence", "--output", "--config", "--sequential", "--max-frames"})
    EXPECT_NE(p.out.find(opt), std::string::npos) << opt;
}

TEST(OfflineCliTest, BadArgumentsExit2WithAShortMessage) {
  // (CLI11's own exit codes were 104-114, and --max-frames abc printed a 310-digit bound)
  for (const std::string args : {"--bogus", "--sequence", "--sequence x --output y --max-frames abc",
                                 "--sequence x --output y --max-frames -1", "--sequence x --output y --max-frames 2.5",
                                 "--sequence x --output y --on-bad-image maybe", "--output y"}) {
    const Proc p = run(args);
    EXPECT_EQ(p.code, 2) << args << ": " << p.out;
    EXPECT_FALSE(p.out.empty()) << args;
    EXPECT_LT(p.out.size(), 300u) << args << ": " << p.out;
  }
  EXPECT_NE(run("--sequence x --output y --max-frames abc").out.find("'abc'"), std::string::npos);
}

TEST(OfflineCliTest, AnOutputThatIsOrHoldsTheSequenceOrIsEmptyIsRefused) {
  // (--output "" cleared files of the working directory and wrote into /; --output equal to the
  // sequence removed a dev sequence's ground-truth masks/)
  namespace fs = std::filesystem;
  const fs::path seq = tmp("seq_copy/corridor");
  fs::remove_all(seq.parent_path());
  fs::create_directories(seq.parent_path());
  fs::copy(kSeq, seq, fs::copy_options::recursive);
  fs::create_directories(seq / "masks");
  { std::ofstream(seq / "masks" / "000000.png") << "ground truth"; }
  for (const fs::path& out : {seq, seq / "out", seq.parent_path(), fs::path(seq.string() + "/")}) {
    const Proc p = run("--sequence " + seq.string() + " --output " + out.string() + " --max-frames 2");
    EXPECT_EQ(p.code, 2) << out << ": " << p.out;
    EXPECT_NE(p.out.find("choose another"), std::string::npos) << p.out;
    EXPECT_TRUE(fs::exists(seq / "masks" / "000000.png")) << out;
    EXPECT_FALSE(fs::exists(seq / "camera_tum.txt")) << out;
  }
  const Proc e = run("--sequence " + seq.string() + " --output '' --max-frames 2");
  EXPECT_EQ(e.code, 2) << e.out;
  EXPECT_NE(e.out.find("empty"), std::string::npos) << e.out;
  // a sibling directory is fine
  EXPECT_EQ(run("--sequence " + seq.string() + " --output " + (seq.parent_path() / "corridor_out").string() + " --max-frames 2 -q").code, 0);
  fs::remove_all(seq.parent_path());
}

TEST(OfflineCliTest, AnOddFirstImageDoesNotSetTheSizeAndNoFrameProcessedIsAFailure) {
  // (a first left image of another size made every later frame "skipped", with exit 0)
  namespace fs = std::filesystem;
  const fs::path seq = tmp("odd_first/corridor");
  fs::remove_all(seq.parent_path());
  fs::create_directories(seq.parent_path());
  fs::copy(kSeq, seq, fs::copy_options::recursive);
  const cv::Mat small(200, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  ASSERT_TRUE(cv::imwrite((seq / "image_2" / "000000.jpg").string(), small));
  const Proc p = run("--sequence " + seq.string() + " --output " + tmp("odd_first_out") + " --max-frames 6 -q");
  EXPECT_EQ(p.code, 0) << p.out;
  EXPECT_NE(p.out.find("5 frames in"), std::string::npos) << p.out;  // the odd one skipped, the rest processed
  // every right image unreadable: nothing processed, exit 1 with a message
  for (const auto& e : fs::directory_iterator(seq / "image_3")) std::ofstream(e.path()) << "not an image";
  const Proc q = run("--sequence " + seq.string() + " --output " + tmp("odd_first_out2") + " --max-frames 4 -q");
  EXPECT_EQ(q.code, 1) << q.out;
  EXPECT_NE(q.out.find("no frame was processed"), std::string::npos) << q.out;
  fs::remove_all(seq.parent_path());
}

TEST(OfflineCliTest, MissingSequenceIsAClearError) {
  const Proc p = run("--sequence /nonexistent/seq --output " + tmp("missing"));
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.out.find("/nonexistent/seq"), std::string::npos) << p.out;
}

TEST(OfflineCliTest, RunWritesTheContractFiles) {
  const std::string out = tmp("run");
  std::filesystem::remove_all(out);
  const Proc p = run("--sequence " + kSeq + " --output " + out + " --max-frames 20 --sequential");
  ASSERT_EQ(p.code, 0) << p.out;
  for (const char* f : {"camera_tum.txt", "camera_kitti.txt", "timing.json", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  // Dense outputs: a mask per frame, the static map.
  for (int i = 0; i < 20; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/masks/%06d.png", i);
    EXPECT_TRUE(std::filesystem::exists(out + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/masks/000020.png"));
  // Keyframes are fused every 5 frames and a point needs 3 of them: 20 frames make a map.
  EXPECT_GT(std::filesystem::file_size(out + "/static_map.ply"), 10000u);
  std::ifstream js(out + "/summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["frames_processed"].get<int>(), 20);
  EXPECT_NE(p.out.find("median"), std::string::npos) << "timing table printed";
}

TEST(OfflineCliTest, CorruptImageIsSkippedOrStopsTheRun) {
  // A copy of the first 6 frames with frame 3's left image corrupted.
  const std::string seq = tmp("corrupt_seq");
  std::filesystem::remove_all(seq);
  for (const char* d : {"image_2", "image_3"}) {
    std::filesystem::create_directories(seq + "/" + d);
    for (int i = 0; i < 6; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "/%06d.jpg", i);
      std::filesystem::copy_file(kSeq + "/" + d + name, seq + "/" + d + name);
    }
  }
  std::filesystem::copy_file(kSeq + "/calib.txt", seq + "/calib.txt");
  {
    std::ofstream t(seq + "/times.txt");
    for (int i = 0; i < 6; ++i) t << i / 15.0 << "\n";
    std::ofstream bad(seq + "/image_2/000003.jpg", std::ios::trunc);
    bad << "not a jpeg";
  }
  const Proc skip = run("--sequence " + seq + " --output " + tmp("corrupt_out") + " --sequential");
  EXPECT_EQ(skip.code, 0) << skip.out;
  EXPECT_NE(skip.out.find("000003"), std::string::npos) << skip.out;
  const Proc stop =
      run("--sequence " + seq + " --output " + tmp("corrupt_out2") + " --on-bad-image stop");
  EXPECT_EQ(stop.code, 1) << stop.out;
}

}  // namespace

namespace {

int countLines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

TEST(OfflineCliTest, ASecondCtrlCWhileSavingKeepsTheReports) {
  // (SA_RESETHAND made the second signal kill the process while it saved: summary.json,
  // timing.json and static_map.ply were lost)
  const std::string seq = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(seq), "needs " << seq);
  for (const int gap_ms : {10, 50, 100}) {
    const std::string out = tmp("sigint2_" + std::to_string(gap_ms));
    std::filesystem::remove_all(out);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::freopen("/dev/null", "w", stderr);
      execl(kBin.c_str(), kBin.c_str(), "--sequence", seq.c_str(), "--output", out.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 600 && countLines(out + "/camera_tum.txt") < 5; ++i) usleep(10000);
    kill(pid, SIGTERM);
    usleep(gap_ms * 1000);
    kill(pid, SIGINT);
    int st = 0;
    ASSERT_EQ(waitpid(pid, &st, 0), pid);
    ASSERT_TRUE(WIFEXITED(st)) << gap_ms << " ms: killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    EXPECT_EQ(WEXITSTATUS(st), 130) << gap_ms;
    EXPECT_TRUE(std::filesystem::exists(out + "/summary.json")) << gap_ms;
    EXPECT_TRUE(std::filesystem::exists(out + "/timing.json")) << gap_ms;
  }
}

TEST(OfflineCliTest, CtrlCEndsCleanlyWithOutputsSaved) {
  const std::string seq = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(seq), "needs " << seq);
  const std::string out = tmp("sigint");
  std::filesystem::remove_all(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stderr);
    execl(kBin.c_str(), kBin.c_str(), "--sequence", seq.c_str(), "--output", out.c_str(),
          "--sequential", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until a few poses are on disk, then interrupt.
  for (int i = 0; i < 600 && countLines(out + "/camera_tum.txt") < 3; ++i) usleep(10000);
  kill(pid, SIGINT);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  const int n = countLines(out + "/camera_tum.txt");
  EXPECT_GE(n, 3);
  EXPECT_LT(n, 150);
  std::ifstream js(out + "/summary.json");
  ASSERT_TRUE(js.good());
  const auto j = nlohmann::json::parse(js);
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_GE(j["frames_processed"].get<int>(), n);
  EXPECT_TRUE(std::filesystem::exists(out + "/timing.json"));
}

}  // namespace

namespace {

// End to end: the offline program in sequential mode over a whole dev sequence, scored
// by dymslam_eval. Thresholds are the tracking issue's targets (half of libviso2's
// errors on dev_corridor: ATE <= 0.2 % of the path, rotation RMSE <= 0.45 deg; ATE <= 1 cm
// on dev_turntable, where big textured objects move in front of a nearly still camera).
struct ObjectBounds {
  int gt_id;
  double min_tracked;     // tracked_fraction
  double max_pos_rmse_m;  // position RMSE after the constant offset
  double min_mask_iou;    // mean per-frame mask IoU
};

void expectAccuracy(const std::string& name, double max_ate_m, double max_rot_deg,
                    const std::vector<ObjectBounds>& objects = {}) {
  const std::string seq = std::string(DYMSLAM_SHARED_DATA) + "/" + name;
  DYMSLAM_SKIP_WITHOUT_DATA(!std::filesystem::exists(seq), "needs " << seq);
  const std::string out = tmp("e2e_" + name);
  std::filesystem::remove_all(out);
  const Proc p = run("--sequence " + seq + " --output " + out + " --sequential -q");
  ASSERT_EQ(p.code, 0) << p.out;
  const std::string eval = std::string(DYMSLAM_BIN_DIR) + "/dymslam_eval " + seq + " " + out +
                           " --json " + out + "/eval.json > /dev/null 2>&1";
  ASSERT_EQ(std::system(eval.c_str()), 0);
  std::ifstream js(out + "/eval.json");
  const auto j = nlohmann::json::parse(js);
  const double ate = j["camera"]["ate_rmse_m"].get<double>();
  const double rot = j["camera"]["rot_rmse_deg"].get<double>();
  EXPECT_LE(ate, max_ate_m) << name;
  EXPECT_LE(rot, max_rot_deg) << name;
  std::printf("%s: ATE %.2f cm, rotation RMSE %.3f deg\n", name.c_str(), ate * 100, rot);
  // Objects (regression bounds a little below the measured figures; see the issue notes).
  for (const ObjectBounds& b : objects) {
    const auto& o = j["objects"][std::to_string(b.gt_id)];
    ASSERT_FALSE(o["est_id"].is_null()) << name << ": object " << b.gt_id << " not found";
    const double tracked = o["tracked_fraction"].get<double>(), pos = o["pos_rmse_m"].get<double>();
    EXPECT_GE(tracked, b.min_tracked) << name << " object " << b.gt_id;
    EXPECT_LE(pos, b.max_pos_rmse_m) << name << " object " << b.gt_id;
    const double iou = o["mask_iou_mean"].is_null() ? 0.0 : o["mask_iou_mean"].get<double>();
    EXPECT_GE(iou, b.min_mask_iou) << name << " object " << b.gt_id;
    std::printf("%s object %d: tracked %.3f, position RMSE %.3f m, mask IoU %.3f\n", name.c_str(), b.gt_id, tracked,
                pos, iou);
  }
  if (!objects.empty()) {
    EXPECT_TRUE(j["false_objects"].empty()) << name << ": " << j["false_objects"].dump();
    // The run's summary counts the objects it found.
    std::ifstream sj(out + "/summary.json");
    EXPECT_EQ(nlohmann::json::parse(sj)["objects"].get<std::size_t>(), objects.size()) << name;
  }
  // Object trajectories are in time order (a new object's earlier frames are written first).
  if (std::filesystem::exists(out + "/objects"))
    for (const auto& d : std::filesystem::directory_iterator(out + "/objects")) {
      std::ifstream in(d.path() / "trajectory_tum.txt");
      double t = 0, last = -1;
      std::string line;
      int lines = 0;
      while (std::getline(in, line)) {
        std::istringstream(line) >> t;
        EXPECT_GT(t, last) << d.path() << " line " << lines + 1;
        last = t;
        ++lines;
      }
      EXPECT_GT(lines, 0) << d.path();
    }
}

// Objects: dev_corridor's platform (1) and crosser (2); dev_turntable's spinning (1) and
// driving (2) objects.
TEST(OfflineEndToEnd, DevCorridorAccuracy) {
  expectAccuracy("dev_corridor", 0.002 * 6.47, 0.45, {{1, 0.95, 0.06, 0.86}, {2, 0.9, 0.02, 0.85}});
}
TEST(OfflineEndToEnd, DevTurntableAccuracy) {
  expectAccuracy("dev_turntable", 0.01, 0.45, {{1, 0.9, 0.07, 0.74}, {2, 0.95, 0.06, 0.85}});
}
// Real KITTI footage against its GPS/INS poses. The bounds are libviso2's figures on the same
// 51 frames (SE(3)-aligned ATE 15.2 cm, rotation RMSE 1.18 deg, measured side by side: the
// baseline the project set out to beat); the real-footage issue's targets (3 cm, 0.6 deg) are
// not met yet (9.6 cm, 0.71 deg).
TEST(OfflineEndToEnd, KittiOdom06CameraBeatsLibviso2) {
  expectAccuracy("real/kitti_odom06_first51", 0.152, 1.18);
}

}  // namespace
