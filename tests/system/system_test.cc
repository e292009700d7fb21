// End-to-end runs of the System on the shipped short sequence: sequential runs
// are identical, threaded runs match them, skipped frames and stops are handled.
#include "dymslam/system/system.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "common/temp_dir.h"

#include "dymslam/core/atomic_file.h"
#include "dymslam/io/sequence.h"
#include "dymslam/pipeline/run_control.h"
#include "dymslam/trajectory/kitti.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

const std::string kSeq = std::string(DYMSLAM_SOURCE_DIR) + "/Examples/data/corridor_short";

struct RunResult {
  std::string tum, kitti;
  RunSummary summary;
  std::uint64_t keyframes_mapped = 0;
  std::uint64_t object_keyframes_mapped = 0;
  std::uint64_t camera_pose_calls = 0, pose_calls = 0;
};

RunResult runSystem(const std::string& out, bool sequential, std::size_t frames,
                    std::size_t skip_frame = SIZE_MAX, std::size_t stop_after = SIZE_MAX) {
  std::filesystem::remove_all(out);
  auto seq = openSequence(kSeq);
  EXPECT_TRUE(seq.ok()) << seq.message();
  auto writer = RunWriter::create(out);
  EXPECT_TRUE(writer.ok());
  Profiler profiler;
  SystemOptions opts;
  opts.sequential = sequential;
  RunResult r;
  std::atomic<std::uint64_t> camera_calls{0}, calls{0};
  opts.on_camera_pose = [&camera_calls](std::uint64_t, double, bool) { camera_calls.fetch_add(1); };
  opts.on_pose = [&calls](std::uint64_t, double, bool) { calls.fetch_add(1); };
  {
    SystemParams params;
    // Threaded, tracking waits for the labels of the frame before as long as they take (on a
    // loaded machine the segmentation of a frame can take longer than the live default, and
    // tracking then goes on with older labels: its poses would differ from the sequential run's).
    params.labels_wait_ms = 60000;
    System system((*seq)->rig(), params, opts, writer->get(), &profiler);
    EXPECT_TRUE(system.start());
    for (std::size_t i = 0; i < frames; ++i) {
      if (i == stop_after) {
        system.stop();
        break;
      }
      InputFrame in;
      if (i == skip_frame) {
        in.skipped = true;
        in.frame.index = i;
        in.frame.timestamp = (*seq)->timestamp(i);
      } else {
        auto f = (*seq)->load(i);
        EXPECT_TRUE(f.ok()) << f.message();
        in.frame = std::move(f.value());
      }
      EXPECT_TRUE(system.feed(std::move(in)));
    }
    EXPECT_TRUE(system.finish());
    r.summary = system.summary();
    r.keyframes_mapped = system.keyframesMapped();
    r.object_keyframes_mapped = system.objectKeyframesMapped();
    r.camera_pose_calls = camera_calls.load();
    r.pose_calls = calls.load();
  }
  writer->reset();
  r.tum = readFile(out + "/camera_tum.txt").value();
  r.kitti = readFile(out + "/camera_kitti.txt").value();
  return r;
}

std::string tmp(const std::string& name) {
  // One unique directory per test process; names inside it tell the uses apart.
  static const std::string base = test::uniqueTempDir("dymslam_system_test");
  return base + "/" + name;
}

TEST(SystemTest, SequentialRunsAreIdenticalAndThreadedMatches) {
  const RunResult a = runSystem(tmp("seq_a"), true, 25);
  const RunResult b = runSystem(tmp("seq_b"), true, 25);
  EXPECT_EQ(a.tum, b.tum);
  EXPECT_EQ(a.kitti, b.kitti);
  EXPECT_EQ(a.summary.frames_processed, 25u);
  // Local mapping ran (keyframes at least System.mapping_min_frames = 5 frames apart).
  EXPECT_GE(a.keyframes_mapped, 3u);
  EXPECT_LE(a.keyframes_mapped, 5u);
  // every frame's camera pose is reported by tracking, then again by the output stage
  EXPECT_EQ(a.camera_pose_calls, 25u);
  EXPECT_EQ(a.pose_calls, 25u);
  // the platform ahead is found from frame 7: its keyframes go to its own map too
  EXPECT_GE(a.object_keyframes_mapped, 1u);
  EXPECT_LE(a.object_keyframes_mapped, a.keyframes_mapped);
  auto poses = parseKittiPoses(a.kitti, "kitti");
  ASSERT_TRUE(poses.ok());
  EXPECT_EQ(poses->size(), 25u);

  const RunResult t = runSystem(tmp("thr"), false, 25);
  auto ta = parseTum(a.tum, "a");
  auto tt = parseTum(t.tum, "t");
  ASSERT_TRUE(ta.ok() && tt.ok());
  ASSERT_EQ(ta->size(), tt->size());
  for (std::size_t i = 0; i < ta->size(); ++i) {
    EXPECT_DOUBLE_EQ((*ta)[i].t, (*tt)[i].t);
    EXPECT_LT(((*ta)[i].T.translation() - (*tt)[i].T.translation()).norm(), 1e-3) << i;
  }
  // The camera moves forward (+z) about 4.6 cm per frame on this sequence.
  EXPECT_GT(ta->back().T.translation().z(), 0.5);
  // Threaded, tracking waits for the segmentation's labels of the frame before
  // (System.wait_for_labels), as in sequential mode: the objects come out the same.
  const auto obj_a = readFile(tmp("seq_a") + "/objects/1/trajectory_tum.txt");
  const auto obj_t = readFile(tmp("thr") + "/objects/1/trajectory_tum.txt");
  ASSERT_TRUE(obj_a.ok() && obj_t.ok());
  EXPECT_FALSE(obj_a->empty());
  EXPECT_EQ(*obj_a, *obj_t);
  // with its velocity (a line per pose, the same times) and prediction (two lines per pose)
  const auto vel_a = readFile(tmp("seq_a") + "/objects/1/velocity.txt");
  const auto pred_a = readFile(tmp("seq_a") + "/objects/1/prediction.txt");
  ASSERT_TRUE(vel_a.ok() && pred_a.ok());
  auto column0 = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line.substr(0, line.find(' ')));
    return out;
  };
  EXPECT_EQ(column0(*vel_a), column0(*obj_a));
  EXPECT_EQ(column0(*pred_a).size(), 2 * column0(*obj_a).size());
  // Every frame's features with their labels; the platform's (object 1) among them from
  // frame 7 on, never before it is found.
  std::ifstream labels(tmp("seq_a") + "/feature_labels.txt");
  std::set<long> frames;
  long first_object_frame = -1, object_lines = 0;
  for (std::string line; std::getline(labels, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    long frame, track;
    double u, v, disparity;
    int label;
    ASSERT_TRUE(in >> frame >> track >> u >> v >> disparity >> label) << line;
    frames.insert(frame);
    if (label == 1) {
      ++object_lines;
      if (first_object_frame < 0) first_object_frame = frame;
    }
  }
  EXPECT_EQ(frames.size(), 25u);
  EXPECT_GE(object_lines, 100);
  EXPECT_GE(first_object_frame, 5);
}

TEST(SystemTest, SkippedFrameKeepsOneKittiLinePerInputFrame) {
  const RunResult r = runSystem(tmp("skip"), true, 12, /*skip_frame=*/5);
  auto poses = parseKittiPoses(r.kitti, "kitti");
  ASSERT_TRUE(poses.ok());
  EXPECT_EQ(poses->size(), 12u);
  auto tum = parseTum(r.tum, "tum");
  ASSERT_TRUE(tum.ok());
  EXPECT_EQ(tum->size(), 11u);
  EXPECT_EQ(r.summary.frames_processed, 11u);
}

TEST(SystemTest, StopMidRunKeepsWhatWasWritten) {
  for (bool sequential : {true, false}) {
    const RunResult r = runSystem(tmp("stop"), sequential, 20, SIZE_MAX, /*stop_after=*/8);
    auto tum = parseTum(r.tum, "tum");
    ASSERT_TRUE(tum.ok());
    EXPECT_LE(tum->size(), 8u);
    EXPECT_GE(tum->size(), 1u) << "sequential=" << sequential;
  }
}

TEST(SystemParamsTest, BadYamlValuesAreAllReported) {
  const std::string path = tmp("params.yaml");
  ASSERT_TRUE(writeFileAtomic(path,
                              "%YAML:1.0\nSystem.queue_capacity: 0\nSystem.local_mapping: 2\n"
                              "System.mapping_min_frames: 0\nSystem.dense_nice: 30\nSystem.labels_wait_ms: 0\n"
                              "System.velocity_window_s: -0.5\n"));
  auto p = loadSystemParams(path);
  ASSERT_FALSE(p.ok());
  for (const char* key : {"System.queue_capacity", "System.local_mapping", "System.mapping_min_frames", "System.dense_nice",
                          "System.labels_wait_ms", "System.velocity_window_s"})
    EXPECT_NE(p.message().find(key), std::string::npos) << key << ": " << p.message();
  for (const char* bad : {"0", "-1", "zero"}) {
    ASSERT_TRUE(writeFileAtomic(path, std::string("%YAML:1.0\nSystem.velocity_window_s: ") + bad + "\n"));
    auto v = loadSystemParams(path);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_NE(v.message().find("System.velocity_window_s"), std::string::npos) << v.message();
  }
  ASSERT_TRUE(writeFileAtomic(path, "%YAML:1.0\nSystem.local_mapping: 0\nSystem.map_feedback: 1\n"
                                    "System.velocity_window_s: 0.5\n"));
  auto q = loadSystemParams(path);
  ASSERT_TRUE(q.ok()) << q.message();
  EXPECT_FALSE(q->local_mapping);
  EXPECT_TRUE(q->map_feedback);
  EXPECT_DOUBLE_EQ(q->velocity_window_s, 0.5);
  EXPECT_DOUBLE_EQ(SystemParams().velocity_window_s, 0.5);
  EXPECT_FALSE(loadSystemParams(tmp("missing.yaml")).ok());
  EXPECT_TRUE(loadSystemParams("").ok());
}

TEST(SystemParamsTest, YamlWithoutAMapOfSettingsIsAnErrorNotACrash) {
  // (these aborted in cv::FileNode::keys / operator[] on a node that is not a map)
  const std::string path = tmp("nomap.yaml");
  for (const char* text : {"%YAML:1.0\n", "%YAML:1.0\n- 1\n- 2\n", "%YAML:1.0\n--- 3\n", "# only a comment\n", "---\n"}) {
    ASSERT_TRUE(writeFileAtomic(path, text));
    Result<SystemParams> p = Error{"not run"};
    ASSERT_NO_THROW(p = loadSystemParams(path)) << text;
    EXPECT_FALSE(p.ok()) << text;
    EXPECT_FALSE(p.message().empty()) << text;
  }
  cv::FileStorage fs("%YAML:1.0\n- 1\n- 2\n", cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  SystemParams sp;
  Status st = Status::Ok();
  ASSERT_NO_THROW(st = sp.load(fs.root()));
  EXPECT_FALSE(st.ok());
}

// A key in a module's section that no module reads (misspelt) is an error; keys of other
// sections (the camera's, for the calibration reader) are not the modules' business.
TEST(SystemParamsTest, MisspeltKeysAreReported) {
  const std::string path = tmp("params_misspelt.yaml");
  ASSERT_TRUE(writeFileAtomic(path,
                              "%YAML:1.0\nSegmentation.min_objekt_features: 3\nDense.fill_hole_max_share: 0.1\n"
                              "Tracker.n_feature: 100\nCamera.fx: 350.0\n"));
  auto p = loadSystemParams(path);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.message().find("Segmentation.min_objekt_features"), std::string::npos) << p.message();
  EXPECT_NE(p.message().find("Tracker.n_feature "), std::string::npos) << p.message();
  EXPECT_EQ(p.message().find("Dense.fill_hole_max_share"), std::string::npos) << p.message();
  EXPECT_EQ(p.message().find("Camera.fx"), std::string::npos) << p.message();
  // a section that looks like a module's
  ASSERT_TRUE(writeFileAtomic(path, "%YAML:1.0\nTracking.n_features: 100\nSegmentaton.seed: 3\nViewer.KeyFrameSize: 0.05\n"));
  auto r = loadSystemParams(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("Tracking.n_features is not a setting (section 'Tracking.', did you mean 'Tracker.'?)"),
            std::string::npos)
      << r.message();
  EXPECT_NE(r.message().find("did you mean 'Segmentation.'"), std::string::npos) << r.message();
  EXPECT_EQ(r.message().find("Viewer"), std::string::npos) << r.message();
  ASSERT_TRUE(writeFileAtomic(path, "%YAML:1.0\nDense.fill_hole_max_share: 0.1\nCamera.fx: 350.0\n"));
  auto q = loadSystemParams(path);
  ASSERT_TRUE(q.ok()) << q.message();
  EXPECT_DOUBLE_EQ(q->dense_params.fill_hole_max_share, 0.1);
}

}  // namespace
}  // namespace dymslam

namespace dymslam {
namespace {

TEST(SystemTest, ADenseStageThatCannotBeSetUpIsAStartErrorNotAnException) {
  // (DenseStage's constructor threw through System's constructor when it could not make the
  // output folders: here a file is where masks/ must go)
  auto seq = openSequence(kSeq);
  ASSERT_TRUE(seq.ok());
  const std::string out = tmp("nomasks");
  std::filesystem::remove_all(out);
  auto writer = RunWriter::create(out);
  ASSERT_TRUE(writer.ok());
  { std::ofstream(out + "/masks") << "a file, not a folder"; }
  SystemParams params;
  SystemOptions opts;
  opts.sequential = true;
  std::unique_ptr<System> system;
  ASSERT_NO_THROW(system = std::make_unique<System>((*seq)->rig(), params, opts, writer->get(), nullptr));
  const Status st = system->start();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("dense"), std::string::npos) << st.message();
}

TEST(SystemTest, LongLossStartsANewMapInTheAtlas) {
  auto seq = openSequence(kSeq);
  ASSERT_TRUE(seq.ok());
  const std::string out = tmp("newmap");
  std::filesystem::remove_all(out);
  auto writer = RunWriter::create(out);
  ASSERT_TRUE(writer.ok());
  SystemParams params;
  params.dense = false;
  SystemOptions opts;
  opts.sequential = true;
  System system((*seq)->rig(), params, opts, writer->get(), nullptr);
  ASSERT_TRUE(system.start());
  // Frames 0..9, six black frames, then the sequence 20 frames later.
  for (int i = 0; i < 24; ++i) {
    InputFrame in;
    const int src = i < 10 ? i : i + 10;
    auto f = (*seq)->load(static_cast<std::size_t>(src));
    ASSERT_TRUE(f.ok());
    in.frame = std::move(f.value());
    in.frame.index = static_cast<std::uint64_t>(i);
    in.frame.timestamp = i / 15.0;
    if (i >= 10 && i < 16) {
      in.frame.left.setTo(0);
      in.frame.right.setTo(0);
    }
    ASSERT_TRUE(system.feed(std::move(in)));
  }
  ASSERT_TRUE(system.finish());
  const RunSummary s = system.summary();
  EXPECT_EQ(s.maps, 2u);
  EXPECT_EQ(s.tracking_losses, 1u);
  EXPECT_GE(s.frames_lost, 5u);
  EXPECT_EQ(s.frames_processed, 24u);
  EXPECT_GE(system.keyframesMapped(), 3u);
}

}  // namespace
}  // namespace dymslam
