// Feature extraction: FAST corners bucketed on a grid, upright ORB descriptors
// (one pyramid level), and a fast Hamming distance.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "dymslam/tracking/tracker_params.h"

namespace dymslam {

class FeatureExtractor {
 public:
  explicit FeatureExtractor(const TrackerParams& params);
  // gray: CV_8UC1. Keypoints are spread over the grid (a quota of ceil(n_features / cells)
  // strongest FAST corners per cell), sorted by row then column; descriptors: one 32-byte row per keypoint. Blank images give none.
  // Focus boxes (optional): in each, the strongest corner not taken yet of every
  // focus_cell_px square cell is added (params.focus_cell_px > 0).
  void extract(const cv::Mat& gray, std::vector<cv::KeyPoint>* keypoints, cv::Mat* descriptors,
               const std::vector<cv::Rect>& focus = {}) const;

 private:
  TrackerParams params_;
  cv::Ptr<cv::ORB> orb_;
};

// Hamming distance of two 32-byte descriptors (any alignment).
inline int hammingDistance(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  for (int k = 0; k < 4; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, a + 8 * k, 8);
    std::memcpy(&y, b + 8 * k, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

}  // namespace dymslam
