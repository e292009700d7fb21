// SLIC superpixels in Lab colour with an inverse-depth term:
//   D  = |lab_i - lab_c|^2 / N_u^2 + |xy_i - xy_c|^2 / N_s^2      (N_s = grid step S)
//   D' = D + (1/z_i - 1/z_c)^2 / N_d^2   when both the pixel and the centre have depth.
// k-means in local 2S x 2S windows (subsampled assignment during the iterations, one
// full-resolution pass at the end), then connectivity enforcement.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"
#include "dymslam/dense/dense_params.h"

namespace dymslam {

struct Superpixel {
  float L = 0, a = 0, b = 0;  // mean Lab (8-bit OpenCV scale)
  float x = 0, y = 0;         // centroid (px)
  float inv_depth = 0;        // mean 1/z over its pixels with depth; 0 = none
  int count = 0;              // pixels
  int depth_count = 0;        // pixels with depth
};

struct Superpixels {
  cv::Mat labels;                 // CV_32S, superpixel id per pixel (0..size()-1)
  std::vector<Superpixel> sp;
  // The distance's weights (1/N_u^2, 1/N_s^2, 1/N_d^2), reused for the k-NN label rule.
  double w_colour = 0, w_space = 0, w_depth = 0;
  double step = 0;                // grid step S (px)

  int size() const { return static_cast<int>(sp.size()); }
  // The SLIC distance between two superpixels' centres (depth term only if both have depth).
  double distance(int i, int j) const;
};

class SlicDepth {
 public:
  explicit SlicDepth(const DenseParams& params) : params_(params) {}

  // bgr: CV_8UC3 (or CV_8UC1, taken as grey); depth: CV_32F metres, 0 = none, or empty
  // (colour-only SLIC). `use_depth` false ignores the depth (for comparisons).
  Result<Superpixels> compute(const cv::Mat& bgr, const cv::Mat& depth, bool use_depth = true);

 private:
  DenseParams params_;
  // Scratch buffers reused between calls.
  std::vector<float> L_, A_, B_, inv_, dist_;
  std::vector<float> M_, Ls_, As_, Bs_, Is_, Ms_, xcoord_;  // subsampled planes of the iterations
  std::vector<int> label_, labels_s_;
  cv::Mat lab_, grey3_, labels_buf_;
};

}  // namespace dymslam
