// Stereo image sequences on disk (KITTI odometry layout, EuRoC ASL layout),
// delivered as rectified StereoFrames.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

struct SequenceOptions {
  std::string settings_path;  // ORB-SLAM-style settings YAML; overrides calib.txt / sensor.yaml
  bool gray = false;          // KITTI: use image_0/1 even if colour is present (or convert colour to gray)
};

class StereoSequence {
 public:
  virtual ~StereoSequence() = default;
  virtual std::string format() const = 0;  // "kitti" | "euroc"
  virtual const StereoRig& rig() const = 0;
  virtual size_t size() const = 0;
  virtual double timestamp(size_t i) const = 0;  // seconds
  // Rectified pair i (BGR CV_8UC3 for colour sequences, CV_8UC1 for gray). The
  // error names the file: unreadable/corrupt image, size differs from the
  // calibration, left/right sizes differ.
  virtual Result<StereoFrame> load(size_t i) const = 0;
  virtual std::string frameName(size_t i) const = 0;  // e.g. "000042" or the EuRoC timestamp
};

// Detects the layout of `dir`:
//  * KITTI: image_2 + image_3 (preferred) or image_0 + image_1 with .png/.jpg,
//    calib.txt or calib_cam_to_cam.txt (unless opts.settings_path), times.txt
//    (else frame/10 s, with a warning).
//  * EuRoC: dir/mav0/cam0 or dir/cam0 (+ cam1) with data.csv and data/, sensor.yaml
//    (unless opts.settings_path); left/right matched by timestamp, unmatched dropped.
Result<std::unique_ptr<StereoSequence>> openSequence(const std::string& dir, const SequenceOptions& opts = {});

// The rig described by an ORB-SLAM-style settings YAML (rectifying if needed).
// image_size fills a size the file does not give; a size it gives must match
// a non-empty image_size.
Result<StereoRig> rigFromSettings(const std::string& settings_path, cv::Size image_size = cv::Size());

}  // namespace dymslam
