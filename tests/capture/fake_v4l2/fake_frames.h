// Frame source of the fake V4L2 camera: a KITTI-layout stereo sequence
// (image_2/image_3, jpg or png) or, without one, a synthetic moving pattern,
// rendered as one side-by-side YUYV frame of the negotiated size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fake_v4l2 {

class FrameSource {
 public:
  // dir empty: synthetic frames (unlimited).
  explicit FrameSource(const std::string& dir);
  // Number of frames in the sequence (0: synthetic, unlimited).
  std::size_t size() const { return left_.size(); }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  // Renders frame k (k modulo size() for sequences) into `out` (width x height
  // YUYV, `stride` bytes per row; width = 2 * eye width).
  void render(std::uint64_t k, int width, int height, std::size_t stride, std::uint8_t* out) const;

 private:
  std::vector<std::string> left_, right_;
  std::string error_;
};

}  // namespace fake_v4l2
