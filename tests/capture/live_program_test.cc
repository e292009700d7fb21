// dymslam_live end to end against the fake UVC ZED (the shim is preloaded into
// this process, and the spawned program inherits LD_PRELOAD).
#include <gtest/gtest.h>

#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture_test_util.h"
#include "dymslam/eval/evaluate.h"
#include "dymslam/io/sequence.h"
#include "dymslam/trajectory/trajectory.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

using capture_test::contains;
using capture_test::exists;
using capture_test::FakeCameraEnv;
using capture_test::runProgram;
using capture_test::TempDir;

std::vector<std::string> liveArgs(const TempDir& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"--device", capture_test::kFakeDevice, "--calib",
                                capture_test::corridorShort() + "/calib.txt", "--output", out / "run"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// capture_frames.txt: timestamp -> camera sequence index.
std::map<double, std::uint64_t> readCaptureFrames(const std::string& path) {
  std::map<double, std::uint64_t> m;
  std::istringstream in(capture_test::readText(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    unsigned long long idx = 0;
    double t = 0;
    if (std::sscanf(line.c_str(), "%llu %lf", &idx, &t) == 2) m[t] = idx;
  }
  return m;
}

TEST(LiveProgram, HelpNamesTheOptions) {
  auto r = runProgram("dymslam_live", {"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* opt : {"--device", "--resolution", "--fps", "--calib", "--output", "--record", "--frames",
                          "--duration", "--list"})
    EXPECT_TRUE(contains(r.output, opt)) << opt;
}

TEST(LiveProgram, ListsTheFakeZed) {
  FakeCameraEnv env({{"FAKE_V4L2_FORMATS", "1344x376,2560x720"}});
  auto r = runProgram("dymslam_live", {"--list", "--device", capture_test::kFakeDevice});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "/dev/video42: 'ZED (fake V4L2)'")) << r.output;
  EXPECT_TRUE(contains(r.output, "1344x376 @ 15 30 60 100 fps   [ZED vga]")) << r.output;
  EXPECT_TRUE(contains(r.output, "2560x720 @ 15 30 60 fps   [ZED hd720]")) << r.output;
  EXPECT_FALSE(contains(r.output, "3840x1080")) << r.output;
}

TEST(LiveProgram, SetupErrorsExitWith2AndSayWhy) {
  TempDir out;
  FakeCameraEnv env({{"FAKE_V4L2_FORMATS", "1344x376"}});
  auto fps = runProgram("dymslam_live", liveArgs(out, {"--resolution", "hd1080", "--fps", "60"}));
  EXPECT_EQ(fps.exit_code, 2) << fps.output;
  EXPECT_TRUE(contains(fps.output, "valid rates: 15 30")) << fps.output;
  // A calibration for another size (the settings YAML is for 672x376 per eye).
  std::vector<std::string> a = liveArgs(out, {"--resolution", "hd720"});
  a[3] = std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/dev_sequences.yaml";
  auto calib = runProgram("dymslam_live", a);
  EXPECT_EQ(calib.exit_code, 2) << calib.output;
  EXPECT_TRUE(contains(calib.output, "is for 672x376 images")) << calib.output;
  // A format the camera refuses (calib.txt has no image size, so it fits any mode).
  auto refused = runProgram("dymslam_live", liveArgs(out, {"--resolution", "hd720"}));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(contains(refused.output, "refused 2560x720 YUYV: the driver chose 1344x376")) << refused.output;
  auto missing = runProgram("dymslam_live", {"--device", "/dev/video_does_not_exist", "--calib",
                                             capture_test::corridorShort() + "/calib.txt", "--output", out / "m"});
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(contains(missing.output, "no such device")) << missing.output;
}

TEST(LiveProgram, UnplugMidStreamSavesOutputsAndFails) {
  TempDir out;
  FakeCameraEnv env({{"FAKE_V4L2_SEQUENCE", capture_test::corridorShort()}, {"FAKE_V4L2_UNPLUG_AFTER", "12"}});
  auto r = runProgram("dymslam_live", liveArgs(out, {"--frames", "40", "-q"}));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "disconnected after 12 frames")) << r.output;
  EXPECT_TRUE(contains(r.output, "outputs saved")) << r.output;
  for (const char* f : {"camera_tum.txt", "camera_kitti.txt", "timing.json", "summary.json", "capture.json"})
    EXPECT_TRUE(exists(out / "run/" + f)) << f;
  const auto summary = nlohmann::json::parse(capture_test::readText(out / "run/summary.json"));
  EXPECT_GE(summary["frames_processed"].get<int>(), 1);
  EXPECT_LE(summary["frames_processed"].get<int>(), 12);
  const auto capture = nlohmann::json::parse(capture_test::readText(out / "run/capture.json"));
  EXPECT_EQ(capture["frames_delivered"].get<int>(), 12);
  EXPECT_TRUE(contains(capture["end"].get<std::string>(), "disconnected")) << capture.dump();
  auto tum = readTum(out / "run/camera_tum.txt");
  ASSERT_TRUE(tum.ok()) << tum.message();
  EXPECT_GE(tum->size(), 1u);
}

TEST(LiveProgram, CtrlCStopsAndSaves) {
  TempDir out;
  FakeCameraEnv env({{"FAKE_V4L2_SEQUENCE", capture_test::corridorShort()}, {"FAKE_V4L2_LOOP", "1"}});
  auto r = runProgram("dymslam_live", liveArgs(out, {"-q"}), 1.5);
  EXPECT_EQ(r.exit_code, 130) << r.output;
  const auto summary = nlohmann::json::parse(capture_test::readText(out / "run/summary.json"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_GE(summary["frames_processed"].get<int>(), 5);
  EXPECT_TRUE(exists(out / "run/timing.json"));
}

// Replays corridor_short through the fake camera (YUYV, 15 fps: the test is about tracking
// like offline, not about keeping up with 30 fps on a loaded 2-core machine, which the live
// benchmark measures), records the stream, and compares the live trajectory with the offline
// run on the same frames.
TEST(LiveProgram, RecordsAReplayableSequenceAndTracksLikeOffline) {
  TempDir out;
  const std::string seq = capture_test::corridorShort();
  FakeCameraEnv env({{"FAKE_V4L2_SEQUENCE", seq}});
  auto r = runProgram("dymslam_live", liveArgs(out, {"--fps", "15", "--frames", "40", "--record", out / "rec"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "capture-to-pose latency")) << r.output;
  const auto capture = nlohmann::json::parse(capture_test::readText(out / "run/capture.json"));
  const int delivered = capture["frames_delivered"].get<int>();
  EXPECT_EQ(delivered + capture["sequence_gaps"].get<int>(), 40);
  EXPECT_GE(delivered, 20);  // the driver drops a frame only when capture stalls > 3 periods
  EXPECT_GT(capture["latency.capture_to_pose"]["count"].get<int>(), 0);
  const auto timing = nlohmann::json::parse(capture_test::readText(out / "run/timing.json"));
  EXPECT_EQ(timing["mode"], "live");
  EXPECT_TRUE(timing["stages"].contains("latency.capture_to_pose")) << timing.dump();

  // The recording opens as a KITTI sequence and holds the served frames.
  const std::map<double, std::uint64_t> fed = readCaptureFrames(out / "run/capture_frames.txt");
  auto rec = openSequence(out / "rec");
  ASSERT_TRUE(rec.ok()) << rec.message();
  EXPECT_EQ((*rec)->format(), "kitti");
  EXPECT_EQ((*rec)->size() + capture["record_dropped"].get<size_t>(), fed.size());
  EXPECT_NEAR((*rec)->rig().fx, 350.0, 1e-6);
  EXPECT_NEAR((*rec)->rig().baseline, 0.12, 1e-6);
  ASSERT_GE((*rec)->size(), 2u);
  const size_t last = (*rec)->size() - 1;
  auto frame = (*rec)->load(last);
  ASSERT_TRUE(frame.ok()) << frame.message();
  ASSERT_TRUE(fed.count((*rec)->timestamp(last)));
  const std::uint64_t src_index = fed.at((*rec)->timestamp(last));
  cv::Mat src = cv::imread(seq + "/image_2/" + cv::format("%06llu.jpg", (unsigned long long)src_index));
  ASSERT_EQ(src.size(), frame->left.size());
  cv::Mat diff;
  cv::absdiff(src, frame->left, diff);
  EXPECT_LT(cv::mean(diff)[1], 3.0);

  // Offline run on the sequence itself.
  auto off = runProgram("dymslam_offline", {"--sequence", seq, "--output", out / "offline", "--sequential", "-q"});
  ASSERT_EQ(off.exit_code, 0) << off.output;
  auto offline = readTum(out / "offline/camera_tum.txt");
  auto live = readTum(out / "run/camera_tum.txt");
  auto times = readTimes(seq + "/times.txt");
  ASSERT_TRUE(offline.ok() && live.ok() && times.ok());
  // Live stamps are CLOCK_MONOTONIC: map them to sequence times via the camera index.
  Trajectory live_seq_time;
  for (const StampedPose& p : *live) {
    auto it = fed.lower_bound(p.t - 1e-6);
    ASSERT_TRUE(it != fed.end() && std::abs(it->first - p.t) < 1e-5) << p.t;
    ASSERT_LT(it->second, times->size());
    live_seq_time.push_back({(*times)[it->second], p.T});
  }
  const CameraResult cmp = evaluateCamera(live_seq_time, *offline, 0.005);
  EXPECT_GE(cmp.matched, 15);  // live: the system may drop frames on a loaded machine
  ASSERT_TRUE(cmp.ate_rmse_m.has_value());
  ASSERT_GT(cmp.path_length_m, 0.5);  // the corridor run moves; the comparison means something
  std::printf("live vs offline: %d poses matched, ATE %.4f m (unaligned %.4f m), path %.2f m\n", cmp.matched,
              *cmp.ate_rmse_m, cmp.ate_rmse_unaligned_m.value_or(-1), cmp.path_length_m);
  EXPECT_LT(*cmp.ate_rmse_unaligned_m, 0.01 * cmp.path_length_m + 0.005);  // one frame off: ~0.045 m
}

}  // namespace
}  // namespace dymslam
