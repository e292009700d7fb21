// Feature extraction: FAST corners bucketed on a grid, upright 256-bit BRIEF
// descriptors (ORB-like binary tests on a box-smoothed 31x31 patch), and a fast
// Hamming distance.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/tracking/tracker_params.h"

namespace dymslam {

class FeatureExtractor {
 public:
  explicit FeatureExtractor(const TrackerParams& params);
  // gray: CV_8UC1. Keypoints are spread over the grid (at most n_features), sorted by
  // row then column; descriptors: one 32-byte row per keypoint. Blank images give none.
  void extract(const cv::Mat& gray, std::vector<cv::KeyPoint>* keypoints, cv::Mat* descriptors) const;

 private:
  static constexpr int kPatchRadius = 15;
  void describe(const cv::Mat& gray, const std::vector<cv::KeyPoint>& kps, cv::Mat* desc) const;

  TrackerParams params_;
  std::array<std::array<int, 4>, 256> pattern_;  // (x1, y1, x2, y2) per binary test
};

inline int hammingDistance(const std::uint8_t* a, const std::uint8_t* b) {
  const auto* pa = reinterpret_cast<const std::uint64_t*>(a);
  const auto* pb = reinterpret_cast<const std::uint64_t*>(b);
  return __builtin_popcountll(pa[0] ^ pb[0]) + __builtin_popcountll(pa[1] ^ pb[1]) +
         __builtin_popcountll(pa[2] ^ pb[2]) + __builtin_popcountll(pa[3] ^ pb[3]);
}

}  // namespace dymslam
