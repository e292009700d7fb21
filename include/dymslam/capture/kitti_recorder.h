// Writes a rectified stereo stream in the KITTI odometry layout that
// openSequence() / dymslam_offline read back:
//   image_2/%06d.<ext>, image_3/%06d.<ext>   left / right (frames numbered 0, 1, ...)
//   times.txt                                 one timestamp (s) per frame, flushed per frame
//   calib.txt                                 P0..P3 of the rectified rig
//   frames.txt                                "# n index timestamp": the source frame index of each
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam {

// calib.txt text of a rectified rig (P1/P3 carry -fx * baseline).
std::string kittiCalibText(const StereoRig& rig);

class KittiRecorder {
 public:
  // ext: "png" or "jpg". Creates the directories and calib.txt.
  static Result<std::unique_ptr<KittiRecorder>> create(const std::string& dir, const StereoRig& rig,
                                                       const std::string& ext = "png");
  ~KittiRecorder();
  KittiRecorder(const KittiRecorder&) = delete;
  KittiRecorder& operator=(const KittiRecorder&) = delete;

  // Appends one frame (images must have the rig's size).
  Status write(const StereoFrame& frame);
  std::uint64_t framesWritten() const { return count_; }
  const std::string& dir() const { return dir_; }

 private:
  KittiRecorder(std::string dir, StereoRig rig, std::string ext)
      : dir_(std::move(dir)), rig_(rig), ext_(std::move(ext)) {}
  std::string dir_;
  StereoRig rig_;
  std::string ext_;
  std::FILE* times_ = nullptr;
  std::FILE* frames_ = nullptr;
  std::uint64_t count_ = 0;
};

}  // namespace dymslam
