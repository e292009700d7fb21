// Shared implementation of the on-disk sequences (private to dymslam_io).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dymslam/io/sequence.h"
#include "dymslam/io/stereo_rectifier.h"

namespace dymslam::io_detail {

struct FrameFiles {
  std::string left, right;  // full paths
  double timestamp = 0;     // seconds
  std::string name;
};

// Reads and decodes one image; fails (naming the file) when it is missing,
// unreadable, corrupt or truncated. gray: decode to CV_8UC1, else BGR CV_8UC3.
Result<cv::Mat> readImage(const std::string& path, bool gray);

class FileSequence : public StereoSequence {
 public:
  FileSequence(std::string format, StereoRectifier rectifier, std::vector<FrameFiles> frames, bool gray)
      : format_(std::move(format)), rect_(std::move(rectifier)), frames_(std::move(frames)), gray_(gray) {}

  std::string format() const override { return format_; }
  const StereoRig& rig() const override { return rect_.rig(); }
  size_t size() const override { return frames_.size(); }
  double timestamp(size_t i) const override { return i < frames_.size() ? frames_[i].timestamp : 0.0; }
  std::string frameName(size_t i) const override { return i < frames_.size() ? frames_[i].name : std::string(); }
  Result<StereoFrame> load(size_t i) const override;

 private:
  std::string format_;
  StereoRectifier rect_;
  std::vector<FrameFiles> frames_;
  bool gray_;
};

// Loads the settings YAML and reconciles its image size with `image_size`
// (either may be empty; both given must agree).
Result<StereoCalibration> calibrationFromSettings(const std::string& path, cv::Size image_size);
// Whether a settings file describes a camera (Camera.fx, Camera1.fx or LEFT.K); a file
// with only module parameters leaves the dataset's own calibration in charge. An
// unreadable file counts as "has a camera" so that its error is reported.
bool settingsHaveCamera(const std::string& path);

Result<std::unique_ptr<StereoSequence>> openKitti(const std::string& dir, const SequenceOptions& opts);
Result<std::unique_ptr<StereoSequence>> openEuroc(const std::string& root, const SequenceOptions& opts);

}  // namespace dymslam::io_detail
