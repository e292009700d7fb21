// Feature extraction: FAST corners bucketed on a grid, upright ORB descriptors,
// and a fast Hamming distance.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "dymslam/tracking/tracker_params.h"

namespace dymslam {

class FeatureExtractor {
 public:
  explicit FeatureExtractor(const TrackerParams& params);
  // gray: CV_8UC1. Keypoints are spread over the grid (at most n_features), sorted by
  // row then column; descriptors: one 32-byte row per keypoint. Blank images give none.
  void extract(const cv::Mat& gray, std::vector<cv::KeyPoint>* keypoints, cv::Mat* descriptors) const;

 private:
  TrackerParams params_;
  cv::Ptr<cv::ORB> orb_;
};

inline int hammingDistance(const std::uint8_t* a, const std::uint8_t* b) {
  const auto* pa = reinterpret_cast<const std::uint64_t*>(a);
  const auto* pb = reinterpret_cast<const std::uint64_t*>(b);
  return __builtin_popcountll(pa[0] ^ pb[0]) + __builtin_popcountll(pa[1] ^ pb[1]) +
         __builtin_popcountll(pa[2] ^ pb[2]) + __builtin_popcountll(pa[3] ^ pb[3]);
}

}  // namespace dymslam
