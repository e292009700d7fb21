// Capture-to-pose latency measured from outside the System: a thread follows
// the run's camera_tum.txt (RunWriter flushes a line per pose) and, for every
// new line, records now(CLOCK_MONOTONIC) - line timestamp, the frame's kernel
// capture time. Resolution: the polling period (1 ms). Frames without a pose
// (lost) have no line and no sample.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "dymslam/core/profiler.h"

namespace dymslam {

double monotonicSeconds();

class PoseLatencyFollower {
 public:
  PoseLatencyFollower(std::string tum_path, Profiler* profiler, std::string stage = "latency.capture_to_pose")
      : path_(std::move(tum_path)), profiler_(profiler), stage_(std::move(stage)) {}
  ~PoseLatencyFollower() { stop(); }
  void start();
  // Reads what is left and ends the thread.
  void stop();
  std::size_t samples() const { return samples_.load(); }

 private:
  void run();
  std::string path_;
  Profiler* profiler_;
  std::string stage_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> samples_{0};
};

}  // namespace dymslam
