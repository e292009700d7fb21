// CLOCK_MONOTONIC in seconds: the clock of V4L2 kernel timestamps.
#pragma once

#include <time.h>

namespace dymslam {

inline double monotonicSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace dymslam
