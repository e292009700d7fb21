// dymslam_live: runs DymSLAM on a live ZED stereo camera in UVC mode (one YUYV
// frame with left and right side by side) over V4L2, and writes the run's
// outputs as dymslam_offline does, optionally recording the rectified stream.
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "../common/cli_args.h"
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "dymslam/capture/capture_thread.h"
#include "dymslam/capture/kitti_recorder.h"
#include "dymslam/capture/v4l2_camera.h"
#include "dymslam/capture/zed_modes.h"
#include "dymslam/core/atomic_file.h"
#include "dymslam/core/logging.h"
#include "dymslam/output/run_writer.h"
#include "dymslam/pipeline/pipeline_module.h"
#include "dymslam/pipeline/progress_line.h"
#include "dymslam/pipeline/run_control.h"
#include "dymslam/system/system.h"
#include "monotonic_clock.h"

using namespace dymslam;

namespace {

int listAll(const std::string& device) {
  std::vector<DeviceInfo> devices = listDevices("/dev");
  bool seen = false;
  for (const DeviceInfo& d : devices) seen |= d.path == device;
  if (!device.empty() && !seen) devices.push_back(probeDevice(device));
  if (devices.empty()) {
    std::printf("no V4L2 devices (/dev/video*) found\n");
    return 0;
  }
  for (const DeviceInfo& d : devices) std::printf("%s", formatDeviceInfo(d).c_str());
  return 0;
}

std::string captureJson(const CaptureStats& c, const V4l2Camera& cam, const std::string& end_reason,
                        const Profiler& profiler, std::uint64_t record_dropped) {
  nlohmann::ordered_json j;
  j["device"] = cam.config().device;
  j["card"] = cam.card();
  j["width"] = cam.width();
  j["height"] = cam.height();
  j["fps"] = cam.fps();
  j["frames_delivered"] = c.delivered;
  j["frames_pushed"] = c.pushed;
  j["frames_dropped_queue"] = c.dropped;
  j["sequence_gaps"] = c.sequence_gaps;
  j["error_frames"] = c.error_frames;
  j["record_dropped"] = record_dropped;
  j["end"] = end_reason;
  for (const char* stage : {"latency.capture_to_feed", "latency.capture_to_camera_pose", "latency.capture_to_pose"}) {
    const StageStats s = profiler.stats(stage);
    j[stage] = {{"count", s.count}, {"median_ms", s.median_ms}, {"p95_ms", s.p95_ms}, {"max_ms", s.max_ms}};
  }
  return j.dump(2) + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "DymSLAM live: stereo SLAM of a dynamic scene from a ZED camera in UVC mode (V4L2).\n"
      "The camera delivers one YUYV frame with left and right side by side; each half is converted\n"
      "to BGR and rectified with --calib. Writes camera_tum.txt, camera_kitti.txt, timing.json,\n"
      "summary.json, capture.json and capture_frames.txt to --output. The run ends at --frames,\n"
      "--duration, Ctrl-C, or when the camera fails (exit 1, outputs saved).\n"
      "Timestamps are the kernel capture times (CLOCK_MONOTONIC seconds).\n"
      "Exit codes: 0 ok, 1 failure during the run, 2 bad setup, 130 interrupted.",
      "dymslam_live"};
  std::string device = "/dev/video0", resolution = "vga", calib, output, record, config, record_format = "png";
  int fps = 30, buffers = 4;
  long max_frames = 0;
  double duration = 0, stall_s = 3.0;
  bool list = false, quiet = false;
  app.add_option("--device", device, "V4L2 device node")->capture_default_str();
  app.add_option("--resolution", resolution, "ZED mode: vga (1344x376), hd720 (2560x720), hd1080 (3840x1080), hd2k (4416x1242)")
      ->capture_default_str();
  app.add_option("--fps", fps, "Frame rate (vga 15/30/60/100, hd720 15/30/60, hd1080 15/30, hd2k 15)")
      ->capture_default_str();
  app.add_option("--calib", calib,
                 "Calibration: ZED factory SN<serial>.conf, ORB-SLAM-style settings .yaml, or a KITTI "
                 "calib.txt (rectified); chosen by extension");
  app.add_option("--config", config, "Settings YAML with module parameters (default: --calib if it is a .yaml)");
  app.add_option("--output", output, "Output directory (created; files in it are replaced)");
  app.add_option("--record", record,
                 "Also record the rectified stream here in KITTI layout (image_2/, image_3/, times.txt, "
                 "calib.txt; replay it with dymslam_offline)");
  app.add_option("--record-format", record_format, "Recorded image format")->check(CLI::IsMember({"png", "jpg"}))
      ->capture_default_str();
  app.add_option("--frames", max_frames, "Stop after N frames of the camera's stream (delivered + skipped by the driver)")->check(cli::positiveNumber());
  app.add_option("--duration", duration, "Stop after S seconds")->check(cli::positiveNumber());
  app.add_option("--buffers", buffers, "V4L2 mmap buffers")->check(CLI::Range(2, 32))->capture_default_str();
  app.add_option("--stall-timeout", stall_s, "Fail when no frame arrives for S seconds")
      ->check(cli::positiveNumber())->capture_default_str();
  app.add_flag("--list", list, "List the V4L2 devices and the formats they offer, then exit");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (quiet) setLogLevel(LogLevel::kWarn);
  // The capture thread and the pipeline stages own the parallelism; OpenCV's
  // worker threads would only compete with them on a small CPU.
  cv::setNumThreads(1);
  if (list) return listAll(app.count("--device") ? device : "");

  if (calib.empty() || output.empty()) {
    LOG_ERROR << "--calib and --output are required (see --help)";
    return 2;
  }
  auto res = parseZedResolution(resolution);
  if (!res) {
    LOG_ERROR << res.message();
    return 2;
  }
  if (Status st = checkZedMode(*res, fps); !st) {
    LOG_ERROR << st.message();
    return 2;
  }
  auto rectifier = loadCaptureRectifier(calib, *res);
  if (!rectifier) {
    LOG_ERROR << rectifier.message();
    return 2;
  }
  const StereoRig rig = rectifier->rig();
  if (config.empty() && (calib.size() > 5 && (calib.substr(calib.size() - 5) == ".yaml"))) config = calib;
  auto params = loadSystemParams(config);
  if (!params) {
    LOG_ERROR << params.message();
    return 2;
  }
  CameraConfig cam_cfg;
  cam_cfg.device = device;
  cam_cfg.width = zedFrameSize(*res).width;
  cam_cfg.height = zedFrameSize(*res).height;
  cam_cfg.fps = fps;
  cam_cfg.buffers = buffers;
  auto camera = V4l2Camera::open(cam_cfg);
  if (!camera) {
    LOG_ERROR << camera.message();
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
  std::unique_ptr<KittiRecorder> recorder;
  if (!record.empty()) {
    auto r = KittiRecorder::create(record, rig, record_format);
    if (!r) {
      LOG_ERROR << r.message();
      return 2;
    }
    recorder = std::move(r.value());
  }
  auto frames_log = LineFile::open(output + "/capture_frames.txt");
  if (!frames_log) {
    LOG_ERROR << frames_log.message();
    return 2;
  }
  (void)(*frames_log)->append("# index timestamp_s (frames handed to the system; index = camera sequence number)");
  LOG_INFO << "live " << device << " " << zedModeName(*res) << " " << cam_cfg.width << "x" << cam_cfg.height
           << " @ " << (*camera)->fps() << " fps; rig " << rig.width << "x" << rig.height << ", fx " << rig.fx
           << ", baseline " << rig.baseline << " m"
           << (rectifier->identity() ? " (rectified input)" : " (rectifying)");

  installStopSignalHandlers();
  Profiler profiler;
  SystemOptions opts;
  opts.sequential = false;
  opts.input_policy = QueuePolicy::kKeepNewest;
  // Capture-to-pose latency: frame timestamps are kernel capture times (CLOCK_MONOTONIC).
  opts.on_pose = [&profiler](std::uint64_t, double ts, bool estimated) {
    if (estimated) profiler.record("latency.capture_to_pose", (monotonicSeconds() - ts) * 1e3);
  };
  opts.on_camera_pose = [&profiler](std::uint64_t, double ts, bool estimated) {
    if (estimated) profiler.record("latency.capture_to_camera_pose", (monotonicSeconds() - ts) * 1e3);
  };
  System system(rig, *params, opts, writer->get(), &profiler);
  if (Status st = system.start(); !st) {
    LOG_ERROR << st.message();
    return 1;
  }

  // Recording runs on its own thread; if it falls behind, frames are not recorded (counted).
  std::shared_ptr<SpscQueue<StereoFrame>> record_q;
  std::unique_ptr<PipelineModule<StereoFrame, int>> record_module;
  std::uint64_t record_dropped = 0;
  if (recorder) {
    record_q = std::make_shared<SpscQueue<StereoFrame>>(64, QueuePolicy::kBlock, "record");
    KittiRecorder* rec = recorder.get();
    record_module = std::make_unique<PipelineModule<StereoFrame, int>>(
        "record",
        [rec](StereoFrame&& f) -> std::optional<int> {
          Status s = rec->write(f);
          if (!s) throw std::runtime_error(s.message());
          return std::nullopt;
        },
        record_q, &profiler);
    if (Status st = record_module->start(); !st) {
      LOG_ERROR << st.message();
      return 1;
    }
  }

  CaptureOptions cap_opts;
  cap_opts.max_frames = max_frames > 0 ? static_cast<std::uint64_t>(max_frames) : 0;
  cap_opts.max_duration_s = duration;
  cap_opts.stall_timeout_s = stall_s;
  auto queue = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
  V4l2Camera* cam = camera->get();
  CaptureThread capture(std::move(camera.value()), rectifier.value(), queue, cap_opts, &profiler);
  if (Status st = capture.start(); !st) {
    LOG_ERROR << st.message();
    system.stop();
    return 1;
  }

  RunSummary summary;
  summary.sequence = device;
  ProgressLine progress("live", max_frames > 0 ? static_cast<std::size_t>(max_frames) : 0);
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t fed = 0;
  bool system_ended = false;
  while (!stopRequested()) {
    std::optional<StereoFrame> f = queue->popFor(std::chrono::milliseconds(100));
    if (!f) {
      if (queue->finished()) break;
      continue;
    }
    const std::uint64_t index = f->index;
    const double ts = f->timestamp;
    char line[64];
    std::snprintf(line, sizeof(line), "%llu %.9f", static_cast<unsigned long long>(index), ts);
    (void)(*frames_log)->append(line);
    if (record_q && !record_q->tryPush(StereoFrame(*f))) ++record_dropped;
    InputFrame in;
    in.frame = std::move(*f);
    if (!system.feed(std::move(in))) {
      system_ended = true;
      break;
    }
    profiler.record("latency.capture_to_feed", (monotonicSeconds() - ts) * 1e3);
    ++fed;
    if (progress.due(fed)) {
      const CaptureStats c = capture.stats();
      progress.update(fed, "delivered " + std::to_string(c.delivered) + " | dropped " +
                               std::to_string(c.dropped + c.sequence_gaps + system.summary().frames_dropped));
    } else {
      progress.update(fed);
    }
  }
  summary.interrupted = stopRequested();
  if (summary.interrupted) {
    LOG_WARN << "interrupted: stopping and saving what was computed";
  }
  capture.stop();
  queue->close();
  const Status capture_status = capture.join();
  if (summary.interrupted) system.stop();
  Status st = system.finish();
  Status rec_status;
  if (record_module) {
    record_q->close();
    record_module->join();
    rec_status = record_module->status();
  }
  {
    const CaptureStats c = capture.stats();
    progress.finish("delivered " + std::to_string(c.delivered) + " | dropped " +
                    std::to_string(c.dropped + c.sequence_gaps + system.summary().frames_dropped));
  }
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const CaptureStats cs = capture.stats();
  const RunSummary counts = system.summary();
  summary.frames_total = cs.delivered + cs.sequence_gaps;
  takeSystemCounts(counts, &summary);
  summary.frames_dropped = counts.frames_dropped + cs.dropped + cs.sequence_gaps;
  summary.mode = "live";

  Status w1 = (*writer)->writeTiming(profiler, summary);
  Status w2 = (*writer)->writeSummary(summary);
  Status w3 = writeFileAtomic(output + "/capture.json",
                              captureJson(cs, *cam, capture.endReason(), profiler, record_dropped));
  std::fprintf(stderr, "\n%s", profiler.table().c_str());
  const StageStats lat = profiler.stats("latency.capture_to_pose");
  std::fprintf(stderr,
               "camera: %llu frames delivered, %llu driver gaps, %llu dropped by the capture queue; system: "
               "%llu processed, %llu dropped, %llu lost\n",
               static_cast<unsigned long long>(cs.delivered), static_cast<unsigned long long>(cs.sequence_gaps),
               static_cast<unsigned long long>(cs.dropped),
               static_cast<unsigned long long>(summary.frames_processed),
               static_cast<unsigned long long>(counts.frames_dropped),
               static_cast<unsigned long long>(summary.frames_lost));
  const StageStats cam_lat = profiler.stats("latency.capture_to_camera_pose");
  std::fprintf(stderr, "capture-to-camera-pose latency (tracking): median %.1f ms, p95 %.1f ms (%zu poses)\n",
               cam_lat.median_ms, cam_lat.p95_ms, cam_lat.count);
  std::fprintf(stderr, "capture-to-pose latency (written with the objects): median %.1f ms, p95 %.1f ms (%zu poses); "
               "%.2f s, %.1f frames/s\n",
               lat.median_ms, lat.p95_ms, lat.count, summary.wall_s,
               summary.wall_s > 0 ? summary.frames_processed / summary.wall_s : 0.0);
  if (recorder)
    std::fprintf(stderr, "recorded %llu frames to %s (%llu not recorded: recorder behind)\n",
                 static_cast<unsigned long long>(recorder->framesWritten()), record.c_str(),
                 static_cast<unsigned long long>(record_dropped));
  std::fprintf(stderr, "outputs in %s\n", output.c_str());
  int rc = summary.interrupted ? 130 : 0;
  if (!capture_status.ok()) {
    LOG_ERROR << capture_status.message() << " (run ended; outputs saved)";
    rc = 1;
  }
  if (!st) {
    LOG_ERROR << st.message();
    rc = 1;
  }
  if (!rec_status) {
    LOG_ERROR << rec_status.message();
    rc = 1;
  }
  if (!w1 || !w2 || !w3) {
    LOG_ERROR << (!w1 ? w1.message() : !w2 ? w2.message() : w3.message());
    rc = 1;
  }
  if (system_ended && rc == 0 && !summary.interrupted) rc = 1;
  return rc;
}
