#include "dymslam/dense/motion_check.h"

#include <algorithm>
#include <cmath>


namespace dymslam {

std::vector<std::vector<float>> superpixelWarpCosts(const Superpixels& sp, const cv::Mat& grey_cur,
                                                    const cv::Mat& depth, const cv::Mat& grey_prev,
                                                    const StereoRig& rig, const std::vector<MotionModelWarp>& models,
                                                    const MotionCheckOptions& opt) {
  const int M = sp.size(), K = static_cast<int>(models.size());
  std::vector<std::vector<float>> costs(M, std::vector<float>(K, -1.0f));
  if (M == 0 || K == 0 || depth.empty() || grey_cur.size() != sp.labels.size() || depth.size() != sp.labels.size() ||
      grey_prev.size() != sp.labels.size() || grey_cur.type() != CV_32F || grey_prev.type() != CV_32F)
    return costs;
  std::vector<Eigen::Matrix3f> R(K);
  std::vector<Eigen::Vector3f> t(K);
  for (int m = 0; m < K; ++m) {
    R[m] = models[m].T_prev_cur.linear().cast<float>();
    t[m] = models[m].T_prev_cur.translation().cast<float>();
  }
  std::vector<double> sum(static_cast<std::size_t>(M) * K, 0.0);
  std::vector<int> n(static_cast<std::size_t>(M) * K, 0);
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy;
  const int stride = std::max(1, opt.stride);
  for (int y = 0; y < depth.rows; y += stride) {
    const float* z = depth.ptr<float>(y);
    const float* g = grey_cur.ptr<float>(y);
    const int* s = sp.labels.ptr<int>(y);
    for (int x = 0; x < depth.cols; x += stride) {
      if (!(z[x] > 0)) continue;
      const Eigen::Vector3f p((x - cx) * z[x] / fx, (y - cy) * z[x] / fy, z[x]);
      for (int m = 0; m < K; ++m) {
        const Eigen::Vector3f q = R[m] * p + t[m];
        if (q.z() < 0.05f) continue;
        float v;
        if (!sampleBilinear(grey_prev, fx * q.x() / q.z() + cx, fy * q.y() / q.z() + cy, &v)) continue;
        const std::size_t i = static_cast<std::size_t>(s[x]) * K + m;
        sum[i] += std::min(opt.truncate, std::abs(g[x] - v));
        ++n[i];
      }
    }
  }
  for (int i = 0; i < M; ++i)
    for (int m = 0; m < K; ++m) {
      const std::size_t j = static_cast<std::size_t>(i) * K + m;
      if (n[j] >= opt.min_pixels) costs[i][m] = static_cast<float>(sum[j] / n[j]);
    }
  return costs;
}

int relabelByMotion(const Superpixels& sp, const std::vector<std::vector<float>>& costs,
                    const std::vector<MotionModelWarp>& models, const MotionCheckOptions& opt,
                    std::vector<int>* sp_labels) {
  const int M = sp.size(), K = static_cast<int>(models.size());
  if (static_cast<int>(costs.size()) != M || static_cast<int>(sp_labels->size()) != M) return 0;
  int changed = 0;
  for (int s = 0; s < M; ++s) {
    int own = -1;
    for (int m = 0; m < K; ++m)
      if (models[m].label == (*sp_labels)[s]) own = m;
    if (own < 0 || costs[s][own] < 0) continue;
    const cv::Point centre(static_cast<int>(sp.sp[s].x), static_cast<int>(sp.sp[s].y));
    int best = own;
    for (int m = 0; m < K; ++m) {
      if (m == own || costs[s][m] < 0) continue;
      if (!models[m].region.empty() && !models[m].region.contains(centre)) continue;
      if (costs[s][m] < costs[s][best]) best = m;
    }
    if (best == own) continue;
    const double c_own = costs[s][own], c_best = costs[s][best];
    if (c_best < opt.ratio * c_own && c_own - c_best >= opt.min_gain) {
      (*sp_labels)[s] = models[best].label;
      ++changed;
    }
  }
  return changed;
}

}  // namespace dymslam
