// Coloured point clouds and binary little-endian PLY (x y z float, red green blue uchar).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"

namespace dymslam {

struct ColoredCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<std::uint8_t, 3>> rgb;  // red, green, blue

  std::size_t size() const { return xyz.size(); }
  void append(const ColoredCloud& other, const SE3& T = SE3::Identity());
};

// Bytes of a binary PLY holding n points (header included).
std::size_t plyBytes(std::size_t n);

// Writes atomically; the error names the file.
Status writePly(const std::string& path, const ColoredCloud& cloud);
// Reads what writePly writes (binary_little_endian, vertex x y z float + red green blue uchar).
Result<ColoredCloud> readPly(const std::string& path);

}  // namespace dymslam
