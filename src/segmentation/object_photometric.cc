#include "dymslam/segmentation/object_photometric.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/direct_alignment.h"

namespace dymslam {

namespace {

// Normalised box filter of the valid (> 0) disparities, at the valid pixels only: the object's
// surfaces are smooth at this scale, the per-pixel matching noise is not.
cv::Mat smoothDisparity(const cv::Mat& disp, int k) {
  if (k <= 1) return disp;
  cv::Mat w = disp > 0, wf, sum, wsum;
  w.convertTo(wf, CV_32F, 1.0 / 255);
  cv::boxFilter(disp, sum, CV_32F, cv::Size(k, k), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(wf, wsum, CV_32F, cv::Size(k, k), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::Mat out(disp.size(), CV_32F, cv::Scalar(0));
  const float half = 0.5f * static_cast<float>(k * k);
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x)
      if (disp.at<float>(y, x) > 0 && wsum.at<float>(y, x) >= half) out.at<float>(y, x) = sum.at<float>(y, x) / wsum.at<float>(y, x);
  return out;
}

// Mean |grey difference| of the 3x3 patch around (x, y) of `cur` and around where T puts the
// pixel in `prev`; false when it lands outside. `uv`: the landing point.
bool patchDifference(const cv::Mat& cur, const cv::Mat& prev, const StereoRig& rig, const Eigen::Vector3d& p,
                     const SE3& T, int x, int y, double* diff, Eigen::Vector2d* uv) {
  const Eigen::Vector3d q = T * p;
  if (q.z() < 0.05) return false;
  const double u = rig.fx * q.x() / q.z() + rig.cx, v = rig.fy * q.y() / q.z() + rig.cy;
  double s = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      float val;
      if (x + dx < 0 || y + dy < 0 || x + dx >= cur.cols || y + dy >= cur.rows) return false;
      if (!sampleBilinear(prev, static_cast<float>(u + dx), static_cast<float>(v + dy), &val)) return false;
      s += std::abs(val - cur.at<float>(y + dy, x + dx));
    }
  *diff = s / 9.0;
  *uv = Eigen::Vector2d(u, v);
  return true;
}

}  // namespace

void stereoPoints(const TrackedFrame& frame, const std::vector<int>& feats, std::vector<cv::Point2f>* points,
                  std::vector<float>* disparities) {
  points->clear();
  disparities->clear();
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.u_right < 0) continue;
    points->push_back(f.kp.pt);
    disparities->push_back(f.kp.pt.x - f.u_right);
  }
}

void seedPoints(const std::vector<Eigen::Vector3d>& uvz, double bf, std::vector<cv::Point2f>* points,
                std::vector<float>* disparities) {
  for (const Eigen::Vector3d& q : uvz) {
    points->emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    disparities->push_back(static_cast<float>(bf / q.z()));
  }
}

bool alignmentHoldsObject(const ObjectAlignResult& r, const ObjectAlignOptions& opt) {
  return r.ok && r.pixels >= opt.min_pixels && 3 * r.pixels >= r.pixels + r.dropped_static;
}

ObjectAlignResult alignObjectPhotometric(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const cv::Mat& cur_right,
                                         const StereoRig& rig, const std::vector<cv::Point2f>& points,
                                         const std::vector<float>& disparities, const SE3& T_static_prev_cur,
                                         const SE3& T_start, const ObjectAlignOptions& opt,
                                         const std::vector<AlignView>& views, const std::vector<SE3>& other_starts) {
  ObjectAlignResult res;
  res.T_prev_cur = T_start;
  if (points.size() < 3 || disparities.size() != points.size() || prev_gray.empty() || cur_gray.empty() ||
      cur_right.empty() || prev_gray.size() != cur_gray.size() || cur_right.size() != cur_gray.size() ||
      prev_gray.type() != CV_8UC1 || cur_gray.type() != CV_8UC1 || cur_right.type() != CV_8UC1)
    return res;
  const cv::Rect image(0, 0, cur_gray.cols, cur_gray.rows);
  float x0 = points[0].x, x1 = x0, y0 = points[0].y, y1 = y0;
  for (const cv::Point2f& p : points) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const cv::Rect region = cv::Rect(cv::Point(static_cast<int>(x0) - opt.margin_px, static_cast<int>(y0) - opt.margin_px),
                                   cv::Point(static_cast<int>(x1) + opt.margin_px + 1, static_cast<int>(y1) + opt.margin_px + 1)) &
                          image;
  if (region.area() < opt.min_pixels) return res;
  std::vector<float> d = disparities;
  std::sort(d.begin(), d.end());
  const double med = d[d.size() / 2];
  if (!(d.front() > 0)) return res;
  const double margin = std::max(opt.disparity_margin, opt.disparity_margin_share * med);
  const std::size_t k = static_cast<std::size_t>(opt.disparity_percentile * static_cast<double>(d.size() - 1) + 0.5);
  const double lo = std::max(0.5, d[k] - margin), hi = d[d.size() - 1 - k] + margin;
  const cv::Mat disp = smoothDisparity(regionDisparity(cur_gray, cur_right, region, lo, hi, opt.block_size), opt.smooth_px);

  // Work in a crop around the region (the pixels may land up to search_px outside it).
  const cv::Rect crop = cv::Rect(region.x - opt.search_px, region.y - opt.search_px, region.width + 2 * opt.search_px,
                                 region.height + 2 * opt.search_px) &
                        image;
  StereoRig rc = rig;
  rc.cx -= crop.x;
  rc.cy -= crop.y;
  rc.width = crop.width;
  rc.height = crop.height;
  const cv::Mat cur = motionCheckImage(cur_gray(crop)), prev = motionCheckImage(prev_gray(crop));
  cv::Mat depth(crop.size(), CV_32F, cv::Scalar(0));
  const double bf = rig.bf();
  for (int y = 0; y < region.height; ++y)
    for (int x = 0; x < region.width; ++x) {
      const float dv = disp.at<float>(y, x);
      if (dv > 0) depth.at<float>(y + region.y - crop.y, x + region.x - crop.x) = static_cast<float>(bf / dv);
    }
  cv::Mat mask = depth > 0;
  if (cv::countNonZero(mask) < opt.min_pixels) return res;
  // every stride-th pixel in x and y: at most about max_samples of them
  const int stride = std::max(2, static_cast<int>(std::lround(std::sqrt(cv::countNonZero(mask) / std::max(1.0, static_cast<double>(opt.max_samples))))));
  PhotometricRefineOptions ro;
  ro.stride = stride;
  ro.max_shift_px = opt.max_shift_px;
  ro.min_pixels = opt.min_pixels / (stride * stride);
  SE3 T1 = refineMotionPhotometric(cur, depth, prev, rc, mask, T_start, ro);
  if (!other_starts.empty()) {
    int n = 0;
    double best = photometricCost(cur, depth, prev, rc, mask, T1, stride, &n);
    for (const SE3& start : other_starts) {
      const SE3 T = refineMotionPhotometric(cur, depth, prev, rc, mask, start, ro);
      int m = 0;
      const double c = photometricCost(cur, depth, prev, rc, mask, T, stride, &m);
      if (m >= ro.min_pixels && (n < ro.min_pixels || c < best)) {
        best = c;
        n = m;
        T1 = T;
      }
    }
  }

  // Pixels the static world's motion explains better leave (a vote over the frame before and
  // the earlier views), then the motion is refined again.
  struct Test {
    cv::Mat grey;
    SE3 T_static, T_object;
  };
  std::vector<Test> tests{{prev, T_static_prev_cur, T1}};
  for (const AlignView& v : views)
    if (!v.gray.empty() && v.gray.size() == cur_gray.size() && v.gray.type() == CV_8UC1)
      tests.push_back({motionCheckImage(v.gray(crop)), v.T_view_cur_static, v.T_view_prev_object * T1});
  // > 0: the static world's motion explains the pixel (x, y) of the crop at depth z better
  const auto staticVote = [&](int x, int y, double z) {
    const Eigen::Vector3d p((x - rc.cx) * z / rc.fx, (y - rc.cy) * z / rc.fy, z);
    int vote = 0;
    for (const Test& t : tests) {
      double d_obj, d_static;
      Eigen::Vector2d uv_obj, uv_static;
      if (!patchDifference(cur, t.grey, rc, p, t.T_object, x, y, &d_obj, &uv_obj) ||
          !patchDifference(cur, t.grey, rc, p, t.T_static, x, y, &d_static, &uv_static) ||
          (uv_obj - uv_static).norm() < opt.min_static_flow_px)
        continue;
      if (d_static + opt.static_margin < d_obj) ++vote;
      else if (d_obj + opt.static_margin < d_static) --vote;
    }
    return vote;
  };
  for (int y = 0; y < crop.height; y += stride)  // the pixels the refinement samples
    for (int x = 0; x < crop.width; x += stride) {
      const float z = depth.at<float>(y, x);
      if (z > 0 && staticVote(x, y, z) > 0) {
        mask.at<std::uint8_t>(y, x) = 0;
        ++res.dropped_static;
      }
    }
  res.pixels = cv::countNonZero(mask);
  if (res.pixels < opt.min_pixels) return res;
  res.pixels = 0;  // the samples used
  for (int y = 0; y < crop.height; y += stride)
    for (int x = 0; x < crop.width; x += stride) res.pixels += mask.at<std::uint8_t>(y, x) ? 1 : 0;
  const SE3 T2 = refineMotionPhotometric(cur, depth, prev, rc, mask, T1, ro);
  res.T_prev_cur = T2;
  res.ok = !T2.isApprox(T_start, 1e-12);
  return res;
}

}  // namespace dymslam
