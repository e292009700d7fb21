// dymslam_offline: runs DymSLAM over a stereo sequence on disk (KITTI or EuRoC
// layout) and writes the run's outputs (see README "Outputs").
#include <chrono>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "../common/cli_args.h"
#include <opencv2/core/utility.hpp>

#include "dymslam/core/logging.h"
#include "dymslam/io/sequence.h"
#include "dymslam/output/run_writer.h"
#include "dymslam/pipeline/progress_line.h"
#include "dymslam/pipeline/run_control.h"
#include "dymslam/system/system.h"

using namespace dymslam;

int main(int argc, char** argv) {
  CLI::App app{
      "DymSLAM offline: stereo SLAM of a dynamic scene over a sequence on disk.\n"
      "Reads a KITTI-odometry layout (image_2/image_3 or image_0/image_1, calib.txt, times.txt)\n"
      "or a EuRoC (ASL) layout (mav0/cam0, mav0/cam1), detected automatically, and writes\n"
      "camera_tum.txt, camera_kitti.txt, timing.json and summary.json to --output.",
      "dymslam_offline"};
  std::string sequence, output, config, on_bad = "skip";
  bool sequential = false, gray = false, quiet = false;
  long max_frames = -1;
  app.add_option("--sequence", sequence, "Sequence directory (KITTI or EuRoC layout)")->required();
  app.add_option("--output", output, "Output directory (created; files in it are replaced)")->required();
  app.add_option("--config", config,
                 "Settings YAML (ORB-SLAM style camera + module parameters); for KITTI, calib.txt "
                 "alone is enough");
  app.add_flag("--sequential", sequential, "Run all stages in one thread (deterministic)");
  app.add_option("--max-frames", max_frames, "Process at most N frames")->check(cli::positiveNumber());
  app.add_flag("--gray", gray, "Use the gray images (image_0/image_1) even if colour ones exist");
  app.add_option("--on-bad-image", on_bad, "What to do with an unreadable image: skip (warn) or stop")
      ->check(CLI::IsMember({"skip", "stop"}));
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (quiet) setLogLevel(LogLevel::kWarn);
  // The pipeline runs one thread per stage; OpenCV's own worker threads would
  // only compete with them on a small CPU.
  cv::setNumThreads(1);

  SequenceOptions seq_opts;
  seq_opts.settings_path = config;
  seq_opts.gray = gray;
  auto seq = openSequence(sequence, seq_opts);
  if (!seq) {
    LOG_ERROR << seq.message();
    return 2;
  }
  StereoSequence& s = **seq;
  auto params = loadSystemParams(config);
  if (!params) {
    LOG_ERROR << params.message();
    return 2;
  }
  if (Status apart = RunWriter::checkApart(output, sequence, "sequence directory"); !apart) {
    LOG_ERROR << apart.message();
    return 2;
  }
  int earlier_outputs = 0;
  auto writer = RunWriter::create(output, &earlier_outputs);
  if (!writer) {
    LOG_ERROR << writer.message();
    return 2;
  }
  if (earlier_outputs > 0) {
    LOG_INFO << "removed " << earlier_outputs << " output files of an earlier run from " << output;
  }
  const std::size_t n = max_frames > 0 ? std::min<std::size_t>(s.size(), max_frames) : s.size();
  const StereoRig& rig = s.rig();
  LOG_INFO << "sequence " << sequence << " (" << s.format() << "): " << s.size() << " frames, "
           << rig.width << "x" << rig.height << ", fx " << rig.fx << ", baseline " << rig.baseline
           << " m; processing " << n << (sequential ? " (sequential)" : " (threaded)");

  installStopSignalHandlers();
  Profiler profiler;
  SystemOptions opts;
  opts.sequential = sequential;
  System system(rig, *params, opts, writer->get(), &profiler);
  Status st = system.start();
  if (!st) {
    LOG_ERROR << st.message();
    return 1;
  }

  RunSummary summary;
  summary.sequence = sequence;
  summary.frames_total = s.size();
  ProgressLine progress("dymslam", n);
  const auto t0 = std::chrono::steady_clock::now();
  bool failed_input = false;
  for (std::size_t i = 0; i < n && !stopRequested(); ++i) {
    InputFrame in;
    Result<StereoFrame> f = [&] {
      ScopedTimer t(&profiler, "input.load");
      return s.load(i);
    }();
    if (f) {
      in.frame = std::move(f.value());
    } else if (on_bad == "skip") {
      LOG_WARN << f.message() << " (frame skipped)";
      ++summary.frames_skipped;
      in.frame.index = i;
      in.frame.timestamp = s.timestamp(i);
      in.skipped = true;
    } else {
      LOG_ERROR << f.message() << " (stopping: --on-bad-image stop)";
      failed_input = true;
      break;
    }
    if (!system.feed(std::move(in))) break;
    progress.update(i + 1);
  }
  summary.interrupted = stopRequested();
  if (summary.interrupted) {
    LOG_WARN << "interrupted: stopping and saving what was computed";
    system.stop();
  }
  st = system.finish();
  progress.finish();
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  takeSystemCounts(system.summary(), &summary);

  Status w1 = (*writer)->writeTiming(profiler, summary);
  Status w2 = (*writer)->writeSummary(summary);
  std::fprintf(stderr, "\n%s", profiler.table().c_str());
  std::fprintf(stderr, "%llu frames in %.2f s (%.1f frames/s), %llu lost, %llu skipped\n",
               static_cast<unsigned long long>(summary.frames_processed), summary.wall_s,
               summary.wall_s > 0 ? summary.frames_processed / summary.wall_s : 0.0,
               static_cast<unsigned long long>(summary.frames_lost),
               static_cast<unsigned long long>(summary.frames_skipped));
  std::fprintf(stderr, "outputs in %s\n", output.c_str());
  if (!st) {
    LOG_ERROR << st.message();
    return 1;
  }
  if (!w1 || !w2) {
    LOG_ERROR << (!w1 ? w1.message() : w2.message());
    return 1;
  }
  if (failed_input) return 1;
  if (summary.interrupted) return 130;
  if (n > 0 && summary.frames_processed == 0) {
    LOG_ERROR << "no frame was processed (all " << summary.frames_skipped << " skipped: see the warnings above)";
    return 1;
  }
  return 0;
}
