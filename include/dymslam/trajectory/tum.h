// TUM RGB-D trajectory format: one pose per line,
//   timestamp tx ty tz qx qy qz qw
// ('#' comments and blank lines are allowed when reading).
#pragma once

#include <string>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

// One line without the trailing newline: time as %.9f, values as %.9g.
std::string formatTumLine(double t, const SE3& T);

// Whole file contents (one formatTumLine + '\n' per pose).
std::string formatTum(const Trajectory& traj);

// Parses TUM text; `name` is used in error messages as name:line.
Result<Trajectory> parseTum(const std::string& text, const std::string& name);

Result<Trajectory> readTum(const std::string& path);

// Writes atomically (creates parent directories).
Status writeTum(const std::string& path, const Trajectory& traj);

}  // namespace dymslam
