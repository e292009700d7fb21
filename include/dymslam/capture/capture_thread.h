// CaptureThread: runs a V4l2Camera on its own thread and turns every
// side-by-side YUYV frame into a rectified StereoFrame (BGR) pushed into a
// SpscQueue (live runs: QueuePolicy::kKeepNewest, so a slow consumer only
// loses frames, counted by the queue).
//
//   auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
//   CaptureThread cap(std::move(camera), rectifier, q, options, &profiler);
//   cap.start();  ...  while (auto f = q->pop()) use(*f);   // q closes when capture ends
//   Status st = cap.join();   // error: the device vanished / stalled / failed
//
// StereoFrame.index = the driver's frame sequence number, timestamp = the
// kernel timestamp (CLOCK_MONOTONIC seconds).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "dymslam/capture/v4l2_camera.h"
#include "dymslam/core/profiler.h"
#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/io/stereo_rectifier.h"
#include "dymslam/pipeline/spsc_queue.h"

namespace dymslam {

struct CaptureOptions {
  std::uint64_t max_frames = 0;  // stop after this many camera frames, delivered + skipped by the driver (0: no limit)
  double max_duration_s = 0;     // stop after this long streaming (0: no limit)
  int poll_timeout_ms = 200;     // one wait for a frame
  double stall_timeout_s = 3.0;  // no frame for this long: error (device stalled)
};

struct CaptureStats {
  std::uint64_t delivered = 0;      // frames dequeued from the driver
  std::uint64_t pushed = 0;         // frames pushed into the queue
  std::uint64_t dropped = 0;        // pushed frames the queue replaced before the consumer took them
  std::uint64_t sequence_gaps = 0;  // frames the driver skipped
  std::uint64_t error_frames = 0;   // bad buffers re-queued (EIO, short)
  double first_timestamp = 0, last_timestamp = 0;
};

class CaptureThread {
 public:
  CaptureThread(std::unique_ptr<V4l2Camera> camera, StereoRectifier rectifier,
                std::shared_ptr<SpscQueue<StereoFrame>> output, CaptureOptions options = {},
                Profiler* profiler = nullptr);
  ~CaptureThread();  // stop() + join()
  CaptureThread(const CaptureThread&) = delete;
  CaptureThread& operator=(const CaptureThread&) = delete;

  Status start();  // STREAMON and the thread; error if the camera cannot stream
  void stop();     // asks the thread to end (any thread)
  // Waits for the end. Ok when it ended by a limit, stop() or a closed queue;
  // else the camera's error (e.g. "camera /dev/video0 disconnected ...").
  Status join();
  bool ended() const { return ended_.load(std::memory_order_acquire); }
  CaptureStats stats() const;
  // Why the capture ended ("frame limit", "duration", "stopped", "queue closed", or the error).
  std::string endReason() const;
  const V4l2Camera& camera() const { return *camera_; }

 private:
  void run();
  void finish(Status status, const std::string& reason);

  std::unique_ptr<V4l2Camera> camera_;
  StereoRectifier rectifier_;
  std::shared_ptr<SpscQueue<StereoFrame>> output_;
  CaptureOptions options_;
  Profiler* profiler_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, ended_{false};
  std::atomic<std::uint64_t> delivered_{0}, pushed_{0}, gaps_{0}, errors_{0};
  mutable std::mutex mutex_;
  Status status_;
  std::string reason_;
  double first_ts_ = 0, last_ts_ = 0;
};

}  // namespace dymslam
