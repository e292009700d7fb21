#include "dymslam/core/profiler.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace dymslam {

StageStats computeStats(std::vector<double> s) {
  StageStats st;
  if (s.empty()) return st;
  std::sort(s.begin(), s.end());
  st.count = s.size();
  st.total_ms = std::accumulate(s.begin(), s.end(), 0.0);
  st.mean_ms = st.total_ms / static_cast<double>(s.size());
  const std::size_t n = s.size();
  st.median_ms = (n % 2 == 1) ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  // Nearest-rank 95th percentile: the smallest value with >= 95 % of samples at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n)));
  st.p95_ms = s[std::max<std::size_t>(rank, 1) - 1];
  st.max_ms = s.back();
  return st;
}

void Profiler::record(const std::string& stage, double ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = samples_.find(stage);
  if (it == samples_.end()) {
    order_.push_back(stage);
    it = samples_.emplace(stage, std::vector<double>{}).first;
  }
  it->second.push_back(ms);
}

StageStats Profiler::stats(const std::string& stage) const {
  std::vector<double> copy;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = samples_.find(stage);
    if (it == samples_.end()) return {};
    copy = it->second;
  }
  return computeStats(std::move(copy));
}

std::vector<std::pair<std::string, StageStats>> Profiler::all() const {
  std::vector<std::string> order;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    order = order_;
  }
  std::vector<std::pair<std::string, StageStats>> out;
  for (const auto& name : order) out.emplace_back(name, stats(name));
  return out;
}

std::string Profiler::table() const {
  const auto rows = all();
  std::size_t w = 5;
  for (const auto& r : rows) w = std::max(w, r.first.size());
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-*s %7s %9s %9s %9s %9s\n", static_cast<int>(w), "stage", "count",
                "mean ms", "median", "p95", "max");
  out += buf;
  for (const auto& [name, st] : rows) {
    std::snprintf(buf, sizeof(buf), "%-*s %7zu %9.2f %9.2f %9.2f %9.2f\n", static_cast<int>(w),
                  name.c_str(), st.count, st.mean_ms, st.median_ms, st.p95_ms, st.max_ms);
    out += buf;
  }
  return out;
}

void Profiler::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  order_.clear();
  samples_.clear();
}

}  // namespace dymslam
