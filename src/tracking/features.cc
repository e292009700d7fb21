#include "dymslam/tracking/features.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace dymslam {
namespace {

bool strongerFirst(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  if (a.response != b.response) return a.response > b.response;
  if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
  return a.pt.x < b.pt.x;
}

}  // namespace

FeatureExtractor::FeatureExtractor(const TrackerParams& params) : params_(params) {
  // One pyramid level: descriptors on the full-resolution image only. With provided
  // keypoints ORB keeps their angle, so angle = 0 gives upright (unsteered) descriptors.
  orb_ = cv::ORB::create(params.n_features, 1.2f, 1, params.border - 1, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                         params.fast_threshold);
}

void FeatureExtractor::extract(const cv::Mat& gray, std::vector<cv::KeyPoint>* keypoints,
                               cv::Mat* descriptors) const {
  keypoints->clear();
  *descriptors = cv::Mat(0, 32, CV_8U);
  const int b = params_.border;
  if (gray.empty() || gray.cols <= 2 * b + 8 || gray.rows <= 2 * b + 8) return;

  const int x0 = b, y0 = b, w = gray.cols - 2 * b, h = gray.rows - 2 * b;
  const int gc = params_.grid_cols, gr = params_.grid_rows;
  const int n_cells = gc * gr;
  const int per_cell = std::max(1, (params_.n_features + n_cells - 1) / n_cells);

  // One FAST pass at the low threshold; each cell keeps its strongest corners, so weak
  // corners (below fast_threshold) only survive in cells that lack strong ones.
  // FAST needs a 3 px ring around each corner: detect on the inner region padded by 3.
  const int pad = 3;
  cv::Rect inner(x0 - pad, y0 - pad, w + 2 * pad, h + 2 * pad);
  std::vector<cv::KeyPoint> all;
  cv::FAST(gray(inner), all, params_.fast_min_threshold, true);

  std::vector<std::vector<cv::KeyPoint>> cells(n_cells);
  for (auto& kp : all) {
    kp.pt.x += inner.x;
    kp.pt.y += inner.y;
    if (kp.pt.x < x0 || kp.pt.y < y0 || kp.pt.x >= x0 + w || kp.pt.y >= y0 + h) continue;
    const int cx = std::min(gc - 1, std::max(0, static_cast<int>((kp.pt.x - x0) * gc / w)));
    const int cy = std::min(gr - 1, std::max(0, static_cast<int>((kp.pt.y - y0) * gr / h)));
    cells[cy * gc + cx].push_back(kp);
  }

  for (int cy = 0; cy < gr; ++cy) {
    for (int cx = 0; cx < gc; ++cx) {
      auto& cell = cells[cy * gc + cx];
      if (static_cast<int>(cell.size()) > per_cell) {
        std::partial_sort(cell.begin(), cell.begin() + per_cell, cell.end(), strongerFirst);
        cell.resize(per_cell);
      }
      for (auto& kp : cell) {
        kp.angle = 0;  // upright descriptors: in-plane rotation between frames is small
        kp.octave = 0;
        kp.size = 31;
        keypoints->push_back(kp);
      }
    }
  }
  std::sort(keypoints->begin(), keypoints->end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
    return a.pt.x < b.pt.x;
  });
  if (keypoints->empty()) return;
  cv::Mat desc;
  orb_->compute(gray, *keypoints, desc);  // drops keypoints too close to the border (none here)
  if (desc.empty()) keypoints->clear();
  *descriptors = desc.empty() ? cv::Mat(0, 32, CV_8U) : desc;
}

}  // namespace dymslam
