#include "pose_latency.h"

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace dymslam {

double monotonicSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void PoseLatencyFollower::start() {
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void PoseLatencyFollower::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void PoseLatencyFollower::run() {
  std::FILE* f = nullptr;
  std::string partial;
  char buf[4096];
  for (;;) {
    const bool last_round = stop_.load();
    if (!f) f = std::fopen(path_.c_str(), "r");
    if (f) {
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
        const double now = monotonicSeconds();
        partial.append(buf, n);
        std::size_t pos;
        while ((pos = partial.find('\n')) != std::string::npos) {
          const std::string line = partial.substr(0, pos);
          partial.erase(0, pos + 1);
          if (line.empty() || line[0] == '#') continue;
          char* end = nullptr;
          const double t = std::strtod(line.c_str(), &end);
          if (end == line.c_str()) continue;
          if (profiler_) profiler_->record(stage_, (now - t) * 1e3);
          ++samples_;
        }
      }
      std::clearerr(f);
    }
    if (last_round) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (f) std::fclose(f);
}

}  // namespace dymslam
