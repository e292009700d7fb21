// EuRoC MAV ground truth: mav0/state_groundtruth_estimate0/data.csv
//   timestamp[ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z, (velocities, biases...)
// gives T_world_body; mav0/cam0/sensor.yaml's T_BS (body <- cam0 sensor)
// turns it into camera poses T_world_cam = T_world_body * T_BS.
#pragma once

#include <string>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

// Body poses from data.csv text (times converted to seconds).
Result<Trajectory> parseEurocGroundTruthCsv(const std::string& text, const std::string& name);

// Extracts the 16 numbers of "T_BS: ... data: [ ... ]" from sensor.yaml text
// (tolerant of layout: any whitespace/commas/line breaks inside the list).
Result<SE3> parseEurocTBS(const std::string& yaml_text, const std::string& name);

// True if `dir` or `dir/mav0` holds state_groundtruth_estimate0/data.csv.
bool isEurocDir(const std::string& dir);

// Camera (cam0) trajectory from a EuRoC sequence dir (the one containing mav0/
// or mav0/ itself), expressed relative to the first camera pose (world =
// first camera), times in seconds.
Result<Trajectory> loadEurocCameraGroundTruth(const std::string& dir);

}  // namespace dymslam
