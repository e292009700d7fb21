#include "dymslam/tracking/stereo_matcher.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "dymslam/tracking/features.h"

namespace dymslam {
namespace {

// Zero-mean SAD of the (2w+1)^2 patches at (u_left, v) and (ur, v), scaled by n (integers);
// dm = n * (mean_left - mean_right).
int zsad(const cv::Mat& left_gray, const cv::Mat& right_gray, int u_left, int ur, int v, int w, int n, int dm) {
  int sad = 0;
  for (int y = -w; y <= w; ++y) {
    const std::uint8_t* pl = left_gray.ptr<std::uint8_t>(v + y) + u_left;
    const std::uint8_t* pr = right_gray.ptr<std::uint8_t>(v + y) + ur;
    for (int x = -w; x <= w; ++x) sad += std::abs(n * (pl[x] - pr[x]) - dm);
  }
  return sad;
}

// The smallest cost (not on the border of the range) and the sub-sample offset of the
// parabola through it and its neighbours (in [-1, 1]).
bool costMinimum(const int* cost, int span, int* best, double* delta) {
  int b = 0;
  for (int k = 1; k < span; ++k)
    if (cost[k] < cost[b]) b = k;
  if (b == 0 || b == span - 1) return false;
  const double c1 = cost[b - 1], c2 = cost[b], c3 = cost[b + 1];
  const double denom = 2.0 * (c1 + c3 - 2.0 * c2);
  *delta = denom > 0 ? (c1 - c3) / denom : 0.0;
  *best = b;
  return *delta >= -1 && *delta <= 1;
}

}  // namespace

bool refineDisparitySad(const cv::Mat& left_gray, const cv::Mat& right_gray, int u_left, int v,
                        int u_right_guess, int half_window, int search, float* u_right) {
  const int w = half_window;
  if (v - w < 0 || v + w >= left_gray.rows || u_left - w < 0 || u_left + w >= left_gray.cols) return false;
  if (u_right_guess - search - w - 1 < 0 || u_right_guess + search + w + 1 >= right_gray.cols) return false;
  const int n = (2 * w + 1) * (2 * w + 1);

  int sum_l = 0;
  for (int y = -w; y <= w; ++y) {
    const std::uint8_t* pl = left_gray.ptr<std::uint8_t>(v + y);
    for (int x = -w; x <= w; ++x) sum_l += pl[u_left + x];
  }
  // Zero-mean SAD, scaled by n to stay in integers.
  const int span = 2 * search + 1;
  int cost[64];
  for (int k = 0; k < span; ++k) {
    const int ur = u_right_guess - search + k;
    int sum_r = 0;
    for (int y = -w; y <= w; ++y) {
      const std::uint8_t* pr = right_gray.ptr<std::uint8_t>(v + y);
      for (int x = -w; x <= w; ++x) sum_r += pr[ur + x];
    }
    const int dm = sum_l - sum_r;  // n * (mean_l - mean_r)
    cost[k] = zsad(left_gray, right_gray, u_left, ur, v, w, n, dm);
  }
  int best = 0;
  double delta = 0;
  if (!costMinimum(cost, span, &best, &delta)) return false;
  *u_right = static_cast<float>(u_right_guess - search + best + delta);
  return true;
}

bool searchDisparitySad(const cv::Mat& left_gray, const cv::Mat& right_gray, int u_left, int v, int d_min, int d_max,
                        int half_window, double uniqueness, float* u_right) {
  const int w = half_window;
  if (v - w < 0 || v + w >= left_gray.rows || u_left - w < 0 || u_left + w >= left_gray.cols) return false;
  d_min = std::max(d_min, 0);
  d_max = std::min(d_max, u_left - w);  // the right patch stays inside the image
  if (d_max - d_min < 2) return false;
  const int n = (2 * w + 1) * (2 * w + 1);
  int sum_l = 0;
  for (int y = -w; y <= w; ++y) {
    const std::uint8_t* pl = left_gray.ptr<std::uint8_t>(v + y);
    for (int x = -w; x <= w; ++x) sum_l += pl[u_left + x];
  }
  // Column sums of the right rows v-w..v+w, so each candidate's patch sum is a sliding
  // window over them.
  const int span = d_max - d_min + 1;
  const int x0 = u_left - d_max - w, x1 = u_left - d_min + w;  // right columns used
  // Candidates by right column, j = 0 .. span - 1 at ur = u_left - d_max + j (disparity
  // d_max - j): the costs of all of them are summed pixel by pixel of the left patch over
  // contiguous right pixels, a loop the compiler vectorises (the same integers as one
  // candidate at a time).
  thread_local std::vector<int> col, dm, cost_j, cost;
  col.assign(x1 - x0 + 1, 0);
  for (int y = -w; y <= w; ++y) {
    const std::uint8_t* pr = right_gray.ptr<std::uint8_t>(v + y);
    for (int x = x0; x <= x1; ++x) col[x - x0] += pr[x];
  }
  dm.resize(span);
  cost_j.assign(span, 0);
  {
    int sum_r = 0;  // the window of 2w + 1 column sums centred on ur = u_left - d_max + j
    for (int x = 0; x < 2 * w + 1; ++x) sum_r += col[x];
    for (int j = 0; j < span; ++j) {
      if (j > 0) sum_r += col[j + 2 * w] - col[j - 1];
      dm[j] = sum_l - sum_r;
    }
  }
  for (int y = -w; y <= w; ++y) {
    const std::uint8_t* pl = left_gray.ptr<std::uint8_t>(v + y) + u_left;
    const std::uint8_t* pr = right_gray.ptr<std::uint8_t>(v + y) + (u_left - d_max);
    for (int x = -w; x <= w; ++x) {
      const int nl = n * pl[x];
      const std::uint8_t* r = pr + x;
      int* c = cost_j.data();
      const int* m = dm.data();
      for (int j = 0; j < span; ++j) c[j] += std::abs(nl - n * r[j] - m[j]);
    }
  }
  cost.resize(span);
  for (int k = 0; k < span; ++k) cost[k] = cost_j[span - 1 - k];  // k: disparity - d_min
  int best = 0;
  double delta = 0;
  if (!costMinimum(cost.data(), span, &best, &delta)) return false;
  int second = INT_MAX;
  for (int k = 0; k < span; ++k)
    if (std::abs(k - best) > 1) second = std::min(second, cost[k]);
  if (second != INT_MAX && cost[best] >= uniqueness * second) return false;
  // disparity d = d_min + best + delta (cost index k is disparity - d_min)
  *u_right = static_cast<float>(u_left - (d_min + best + delta));
  return true;
}

std::vector<float> matchStereo(const cv::Mat& left_gray, const cv::Mat& right_gray,
                               const std::vector<cv::KeyPoint>& kps_left, const cv::Mat& desc_left,
                               const std::vector<cv::KeyPoint>& kps_right, const cv::Mat& desc_right,
                               const StereoRig& rig, const TrackerParams& params, std::vector<char>* direct) {
  std::vector<float> u_right(kps_left.size(), -1.f);
  if (direct) direct->assign(kps_left.size(), 0);
  if (kps_left.empty() || kps_right.empty() || left_gray.empty() || right_gray.empty()) return u_right;
  const int rows = left_gray.rows;
  // Row index of the right keypoints, widened by the band.
  std::vector<std::vector<int>> by_row(rows);
  for (int j = 0; j < static_cast<int>(kps_right.size()); ++j) {
    const float vr = kps_right[j].pt.y;
    const int r0 = std::max(0, static_cast<int>(std::floor(vr - params.stereo_row_band)));
    const int r1 = std::min(rows - 1, static_cast<int>(std::ceil(vr + params.stereo_row_band)));
    for (int r = r0; r <= r1; ++r) by_row[r].push_back(j);
  }
  const double bf = rig.bf();
  const double d_min = bf / params.max_depth;
  const double d_max = bf / params.min_depth;

  for (int i = 0; i < static_cast<int>(kps_left.size()); ++i) {
    const cv::KeyPoint& kl = kps_left[i];
    const int row = static_cast<int>(std::lround(kl.pt.y));
    // The patches are centred on the pixel (ul, row); the disparity found there is applied
    // at the keypoint's own (sub-pixel) position.
    const int ul = static_cast<int>(std::lround(kl.pt.x));
    if (row < 0 || row >= rows) continue;
    const std::uint8_t* dl = desc_left.ptr<std::uint8_t>(i);
    int best = INT_MAX, second = INT_MAX, best_j = -1;
    for (int j : by_row[row]) {
      const cv::KeyPoint& kr = kps_right[j];
      if (std::abs(kr.pt.y - kl.pt.y) > params.stereo_row_band) continue;
      const double d = kl.pt.x - kr.pt.x;
      if (d < d_min - 1.0 || d > d_max) continue;
      const int dist = hammingDistance(dl, desc_right.ptr<std::uint8_t>(j));
      if (dist < best) {
        second = best;
        best = dist;
        best_j = j;
      } else if (dist < second) {
        second = dist;
      }
    }
    float ur;
    if (best_j < 0 || best > params.stereo_max_hamming ||
        (params.stereo_ratio > 0 && second != INT_MAX && best > params.stereo_ratio * second)) {
      // no descriptor match: direct search along the row
      if (params.stereo_search_uniqueness > 0 &&
          searchDisparitySad(left_gray, right_gray, ul, row,
                             static_cast<int>(std::floor(d_min)), static_cast<int>(std::ceil(d_max)),
                             std::min(3, params.stereo_sad_half_window), params.stereo_search_uniqueness, &ur) &&
          // the cheap 7x7 search, then the sub-pixel refinement with the full window
          refineDisparitySad(left_gray, right_gray, ul, row,
                             static_cast<int>(std::lround(ur)), params.stereo_sad_half_window, 2, &ur)) {
        ur += kl.pt.x - static_cast<float>(ul);
        const double disp = kl.pt.x - ur;
        if (disp >= d_min && disp <= d_max && disp > 0) {
          u_right[i] = ur;
          if (direct) (*direct)[i] = 1;
        }
      }
      continue;
    }
    if (!refineDisparitySad(left_gray, right_gray, ul, row,
                            static_cast<int>(std::lround(kps_right[best_j].pt.x)), params.stereo_sad_half_window,
                            params.stereo_sad_search, &ur))
      continue;
    ur += kl.pt.x - static_cast<float>(ul);
    const double disp = kl.pt.x - ur;
    if (disp < d_min || disp > d_max || disp <= 0) continue;
    u_right[i] = ur;
  }
  return u_right;
}

}  // namespace dymslam
