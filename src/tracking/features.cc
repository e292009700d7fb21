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

// In each focus box, the strongest of `candidates` in every cell_px square cell (cells anchored
// at the box's corner; a corner in two overlapping boxes is taken once).
template <class Take>
void addFocusCorners(const std::vector<cv::Rect>& focus, int cell_px, std::vector<cv::KeyPoint> candidates, Take take) {
  std::sort(candidates.begin(), candidates.end(), strongerFirst);
  std::vector<char> used(candidates.size(), 0);
  for (const cv::Rect& box : focus) {
    if (box.width <= 0 || box.height <= 0) continue;
    const int nc = (box.width + cell_px - 1) / cell_px, nr = (box.height + cell_px - 1) / cell_px;
    std::vector<char> filled(static_cast<std::size_t>(nc) * nr, 0);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (used[k]) continue;
      const cv::Point2f& p = candidates[k].pt;
      if (!box.contains(cv::Point(static_cast<int>(p.x), static_cast<int>(p.y)))) continue;
      const std::size_t c = static_cast<std::size_t>((static_cast<int>(p.y) - box.y) / cell_px) * nc +
                            (static_cast<int>(p.x) - box.x) / cell_px;
      if (filled[c]) continue;
      filled[c] = used[k] = 1;
      take(candidates[k]);
    }
  }
}

}  // namespace

FeatureExtractor::FeatureExtractor(const TrackerParams& params) : params_(params) {
  // One pyramid level: descriptors on the full-resolution image only. With provided
  // keypoints ORB keeps their angle, so angle = 0 gives upright (unsteered) descriptors.
  orb_ = cv::ORB::create(params.n_features, 1.2f, 1, params.border - 1, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                         params.fast_threshold);
}

void FeatureExtractor::extract(const cv::Mat& gray, std::vector<cv::KeyPoint>* keypoints, cv::Mat* descriptors,
                               const std::vector<cv::Rect>& focus) const {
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

  auto take = [&](cv::KeyPoint kp) {
    kp.angle = 0;  // upright descriptors: in-plane rotation between frames is small
    kp.octave = 0;
    kp.size = 31;
    keypoints->push_back(kp);
  };
  const bool focusing = params_.focus_cell_px > 0 && !focus.empty();
  std::vector<cv::KeyPoint> left_over;  // corners a grid cell's quota left out (kept when focusing)
  for (int cy = 0; cy < gr; ++cy) {
    for (int cx = 0; cx < gc; ++cx) {
      auto& cell = cells[cy * gc + cx];
      if (static_cast<int>(cell.size()) > per_cell) {
        std::partial_sort(cell.begin(), cell.begin() + per_cell, cell.end(), strongerFirst);
        if (focusing) left_over.insert(left_over.end(), cell.begin() + per_cell, cell.end());
        cell.resize(per_cell);
      }
      for (auto& kp : cell) take(kp);
    }
  }
  if (focusing) addFocusCorners(focus, params_.focus_cell_px, std::move(left_over), take);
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
