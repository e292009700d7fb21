#include "dymslam/tracking/direct_alignment.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dymslam {

cv::Mat motionCheckImage(const cv::Mat& image) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
  return f;
}

bool sampleBilinear(const cv::Mat& img, float u, float v, float* out) {
  if (!(u >= 0 && v >= 0 && u < img.cols - 1 && v < img.rows - 1)) return false;
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  const float a = u - x, b = v - y;
  const float* r0 = img.ptr<float>(y);
  const float* r1 = img.ptr<float>(y + 1);
  *out = (1 - b) * ((1 - a) * r0[x] + a * r0[x + 1]) + b * ((1 - a) * r1[x] + a * r1[x + 1]);
  return true;
}

namespace {

struct AlignSample {
  Eigen::Vector3f p;  // current camera frame
  float value;        // I_cur
};

// Mean |difference| of the samples under T (landing ones only); n: how many landed.
double meanDifference(const std::vector<AlignSample>& s, const cv::Mat& prev, const StereoRig& rig, const SE3& T,
                      int* n) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  double sum = 0;
  *n = 0;
  for (const AlignSample& a : s) {
    const Eigen::Vector3f q = R * a.p + t;
    if (q.z() < 0.05f) continue;
    float v;
    if (!sampleBilinear(prev, static_cast<float>(rig.fx) * q.x() / q.z() + static_cast<float>(rig.cx),
                static_cast<float>(rig.fy) * q.y() / q.z() + static_cast<float>(rig.cy), &v))
      continue;
    sum += std::abs(v - a.value);
    ++*n;
  }
  return *n > 0 ? sum / *n : 0.0;
}

// Gauss-Newton steps T <- exp(delta) T on one level.
SE3 alignLevel(const std::vector<AlignSample>& s, const cv::Mat& prev, const StereoRig& rig, SE3 T,
               const PhotometricRefineOptions& opt) {
  const double fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy;
  for (int it = 0; it < opt.iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    int n = 0;
    for (const AlignSample& a : s) {
      const Eigen::Vector3d q = T * a.p.cast<double>();
      if (q.z() < 0.05) continue;
      const double iz = 1.0 / q.z();
      const float u = static_cast<float>(fx * q.x() * iz + cx), v = static_cast<float>(fy * q.y() * iz + cy);
      float c, l, r, t, b;
      if (!sampleBilinear(prev, u, v, &c) || !sampleBilinear(prev, u - 1, v, &l) || !sampleBilinear(prev, u + 1, v, &r) ||
          !sampleBilinear(prev, u, v - 1, &t) || !sampleBilinear(prev, u, v + 1, &b))
        continue;
      const double res = c - a.value;
      const Eigen::RowVector2d grad(0.5 * (r - l), 0.5 * (b - t));
      Eigen::Matrix<double, 2, 3> dpi;
      dpi << fx * iz, 0, -fx * q.x() * iz * iz, 0, fy * iz, -fy * q.y() * iz * iz;
      Eigen::Matrix<double, 3, 6> dq;
      dq.leftCols<3>().setIdentity();
      dq.rightCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;  // -[q]x
      const Eigen::Matrix<double, 1, 6> J = grad * dpi * dq;
      const double w = std::abs(res) <= opt.huber ? 1.0 : opt.huber / std::abs(res);
      H += w * J.transpose() * J;
      g += w * J.transpose() * res;
      ++n;
    }
    if (n < opt.min_pixels) break;
    H.diagonal().array() += 1e-6 * H.diagonal().maxCoeff() + 1e-9;
    const Eigen::Matrix<double, 6, 1> d = -H.ldlt().solve(g);
    if (!d.allFinite()) break;
    SE3 D = SE3::Identity();
    const double ang = d.tail<3>().norm();
    if (ang > 1e-12) D.linear() = Eigen::AngleAxisd(ang, d.tail<3>() / ang).toRotationMatrix();
    D.translation() = d.head<3>();
    T = D * T;
    if (d.head<3>().norm() < 1e-5 && ang < 1e-5) break;
  }
  return T;
}

}  // namespace

SE3 refineMotionPhotometric(const cv::Mat& grey_cur, const cv::Mat& depth, const cv::Mat& grey_prev,
                            const StereoRig& rig, const cv::Mat& mask, const SE3& T_start,
                            const PhotometricRefineOptions& opt) {
  if (depth.empty() || mask.size() != depth.size() || grey_cur.size() != depth.size() ||
      grey_prev.size() != depth.size() || grey_cur.type() != CV_32F || grey_prev.type() != CV_32F ||
      mask.type() != CV_8U)
    return T_start;
  const int stride = std::max(1, opt.stride);
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy;
  std::vector<AlignSample> fine, coarse;
  cv::Mat cur_c, prev_c;
  if (opt.coarse_sigma > 0) {
    cv::GaussianBlur(grey_cur, cur_c, cv::Size(0, 0), opt.coarse_sigma);
    cv::GaussianBlur(grey_prev, prev_c, cv::Size(0, 0), opt.coarse_sigma);
  }
  for (int y = 0; y < depth.rows; y += stride) {
    const float* z = depth.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; x += stride) {
      if (!m[x] || !(z[x] > 0)) continue;
      const Eigen::Vector3f p((x - cx) * z[x] / fx, (y - cy) * z[x] / fy, z[x]);
      fine.push_back({p, grey_cur.at<float>(y, x)});
      if (!cur_c.empty()) coarse.push_back({p, cur_c.at<float>(y, x)});
    }
  }
  if (static_cast<int>(fine.size()) < opt.min_pixels) return T_start;
  SE3 T = T_start;
  if (!coarse.empty()) T = alignLevel(coarse, prev_c, rig, T, opt);
  T = alignLevel(fine, grey_prev, rig, T, opt);
  // How far the refinement moved the landing points (px, mean): a limit on the image motion,
  // not on the transform (rotation and translation trade off against each other for a small
  // object far away).
  double moved = 0;
  int nm = 0;
  for (const AlignSample& a : fine) {
    const Eigen::Vector3d q0 = T_start * a.p.cast<double>(), q1 = T * a.p.cast<double>();
    if (q0.z() < 0.05 || q1.z() < 0.05) continue;
    moved += std::hypot(rig.fx * (q1.x() / q1.z() - q0.x() / q0.z()), rig.fy * (q1.y() / q1.z() - q0.y() / q0.z()));
    ++nm;
  }
  if (nm == 0 || moved / nm > opt.max_shift_px) return T_start;
  int n0 = 0, n1 = 0;  // landed samples (before is judged on those that land under the start)
  const double before = meanDifference(fine, grey_prev, rig, T_start, &n0);
  const double after = meanDifference(fine, grey_prev, rig, T, &n1);
  return (n1 >= opt.min_pixels && after < before) ? T : T_start;
}

double photometricCost(const cv::Mat& grey_cur, const cv::Mat& depth, const cv::Mat& grey_prev, const StereoRig& rig,
                       const cv::Mat& mask, const SE3& T, int stride, int* n) {
  *n = 0;
  if (depth.empty() || mask.size() != depth.size() || grey_cur.size() != depth.size() ||
      grey_prev.size() != depth.size() || grey_cur.type() != CV_32F || grey_prev.type() != CV_32F ||
      mask.type() != CV_8U)
    return 0.0;
  std::vector<AlignSample> s;
  stride = std::max(1, stride);
  for (int y = 0; y < depth.rows; y += stride)
    for (int x = 0; x < depth.cols; x += stride) {
      const float z = depth.at<float>(y, x);
      if (!mask.at<std::uint8_t>(y, x) || !(z > 0)) continue;
      s.push_back({Eigen::Vector3f((x - static_cast<float>(rig.cx)) * z / static_cast<float>(rig.fx),
                                   (y - static_cast<float>(rig.cy)) * z / static_cast<float>(rig.fy), z),
                   grey_cur.at<float>(y, x)});
    }
  return meanDifference(s, grey_prev, rig, T, n);
}

cv::Mat regionDisparity(const cv::Mat& left, const cv::Mat& right, cv::Rect region, double lo, double hi, int block) {
  region &= cv::Rect(0, 0, left.cols, left.rows);
  cv::Mat out(region.size(), CV_32F, cv::Scalar(0));
  // A pixel of the region matches at most region.x + region.width - 1 px to its left (a range
  // beyond, or one not finite, would size the matcher's buffers from nonsense).
  hi = std::min(hi, static_cast<double>(region.x + region.width - 1));
  if (region.empty() || !std::isfinite(lo) || !std::isfinite(hi) || lo > hi) return out;
  const int min_d = std::max(0, static_cast<int>(std::floor(lo)));
  int num_d = std::max(16, (static_cast<int>(std::ceil(hi)) - min_d + 1 + 15) / 16 * 16);
  const int x0 = std::max(0, region.x - min_d - num_d - block);
  const cv::Rect band(x0, region.y, region.x + region.width - x0, region.height);
  if (min_d + num_d + block > band.width) num_d = (band.width - min_d - block) / 16 * 16;  // (the image's left edge)
  if (num_d < 16) return out;
  auto sgbm = cv::StereoSGBM::create(min_d, num_d, block, 8 * block * block, 32 * block * block, 1, 31, 10, 0, 0,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat d16;
  sgbm->compute(left(band), right(band), d16);
  for (int y = 0; y < region.height; ++y) {
    const short* s = d16.ptr<short>(y) + (region.x - x0);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < region.width; ++x) {
      const float d = s[x] / 16.0f;
      if (d >= lo && d <= hi) o[x] = d;
    }
  }
  return out;
}

}  // namespace dymslam
