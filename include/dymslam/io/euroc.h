// EuRoC MAV (ASL) dataset files: per-camera sensor.yaml and data.csv.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

struct EurocCamera {
  CameraIntrinsics intrinsics;     // from intrinsics [fu fv cu cv], distortion_coefficients, resolution
  SE3 T_BS = SE3::Identity();      // sensor (camera) pose in the body frame
};

// Reads a cam sensor.yaml (not strict OpenCV YAML; parsed tolerantly).
Result<EurocCamera> loadEurocSensor(const std::string& path);
Result<EurocCamera> parseEurocSensor(const std::string& text, const std::string& path);

// cam0 = left, cam1 = right; T_left_right = inv(T_BS_cam0) * T_BS_cam1.
Result<StereoCalibration> loadEurocCalibration(const std::string& cam0_yaml, const std::string& cam1_yaml);

struct EurocImageEntry {
  std::int64_t timestamp_ns = 0;
  std::string filename;  // relative to the camera's data/ folder
  size_t line = 0;       // 1-based line in data.csv
};

// data.csv: "#timestamp [ns],filename" header (any '#' lines skipped), then
// "<ns>,<file>" per line. Fails on malformed lines and on timestamps that do
// not increase strictly (naming the line).
Result<std::vector<EurocImageEntry>> loadEurocCsv(const std::string& path);
Result<std::vector<EurocImageEntry>> parseEurocCsv(const std::string& text, const std::string& path);

}  // namespace dymslam
