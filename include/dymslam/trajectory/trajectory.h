// Timestamped pose sequences shared by the trajectory readers/writers and the
// evaluation. Poses are T_world_x (x = camera or object), times in seconds.
#pragma once

#include <string>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"

namespace dymslam {

struct StampedPose {
  double t = 0.0;
  SE3 T = SE3::Identity();
};

using Trajectory = std::vector<StampedPose>;

// Reads a times file: one timestamp (seconds) per line; blank lines and '#'
// comments are skipped. Errors name file:line.
Result<std::vector<double>> readTimes(const std::string& path);

// Returns T expressed relative to its first pose: out[i].T = inv(T[0]) * T[i].
Trajectory relativeToFirst(const Trajectory& traj);

}  // namespace dymslam
