// Per-stage timing: every stage records how long each call took; the profile
// feeds timing.json and the table printed at the end of a run. Thread-safe.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace dymslam {

struct StageStats {
  std::size_t count = 0;
  double mean_ms = 0, median_ms = 0, p95_ms = 0, max_ms = 0, total_ms = 0;
};

class Profiler {
 public:
  void record(const std::string& stage, double ms);
  // Stats of one stage (zeros if never recorded).
  StageStats stats(const std::string& stage) const;
  // All stages, in the order they were first recorded.
  std::vector<std::pair<std::string, StageStats>> all() const;
  // A fixed-width table: stage, count, mean, median, p95, max.
  std::string table() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> order_;
  std::map<std::string, std::vector<double>> samples_;
};

// Computes the stats of a sample (nearest-rank percentiles).
StageStats computeStats(std::vector<double> samples_ms);

// Records the lifetime of the scope as one sample of `stage` (no-op if profiler is null).
class ScopedTimer {
 public:
  ScopedTimer(Profiler* profiler, std::string stage)
      : profiler_(profiler), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    if (profiler_) profiler_->record(stage_, elapsedMs());
  }
  double elapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Profiler* profiler_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace dymslam
