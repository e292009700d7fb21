#include "dymslam/dense/stereo_depth.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dymslam {

struct StereoDepth::Impl {
  cv::Ptr<cv::StereoSGBM> sgbm;
  cv::Ptr<cv::StereoSGBM> sgbm_half;  // right disparities of the half-resolution LR check
  int nd_half = 0;
  cv::Mat pad_a, pad_b, raw;
};

StereoDepth::StereoDepth(const StereoRig& rig, const DenseParams& params)
    : rig_(rig), params_(params), impl_(new Impl) {
  const int b = params.block_size;
  const int cn = 1;  // images are matched in grey
  impl_->sgbm = cv::StereoSGBM::create(0, params.num_disparities, b, 8 * cn * b * b, 32 * cn * b * b,
                                       /*disp12MaxDiff=*/-1, params.pre_filter_cap, params.uniqueness_ratio,
                                       params.speckle_window, params.speckle_range,
                                       params.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  if (params.lr_check && !params.lr_check_full) {
    impl_->nd_half = std::max(16, (params.num_disparities / 2 + 15) / 16 * 16);
    const int bh = std::max(3, (b / 2) | 1);
    impl_->sgbm_half = cv::StereoSGBM::create(
        0, impl_->nd_half, bh, 8 * cn * bh * bh, 32 * cn * bh * bh, -1, params.pre_filter_cap, params.uniqueness_ratio,
        params.speckle_window / 4, params.speckle_range,
        params.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  }
}

StereoDepth::~StereoDepth() { delete impl_; }

namespace {

cv::Mat toGray(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat g;
  cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  return g;
}

// SGBM of (a, b) with `a` as reference; the images are padded on the left by the search
// range so that columns near the left border get disparities too. CV_16S, 1/16 px.
cv::Mat sgbmPadded(cv::StereoSGBM& sgbm, const cv::Mat& a, const cv::Mat& b, int pad, cv::Mat* pa, cv::Mat* pb,
                   cv::Mat* raw) {
  cv::copyMakeBorder(a, *pa, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(b, *pb, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  sgbm.compute(*pa, *pb, *raw);
  return (*raw)(cv::Rect(pad, 0, a.cols, a.rows)).clone();
}

}  // namespace

Result<DenseDepth> StereoDepth::compute(const cv::Mat& left, const cv::Mat& right) {
  if (left.empty() || right.empty()) return Error{"dense stereo: empty image"};
  if (left.size() != right.size() || left.type() != right.type())
    return Error{"dense stereo: left and right images differ in size or type"};
  if (left.depth() != CV_8U || (left.channels() != 1 && left.channels() != 3))
    return Error{"dense stereo: images must be 8-bit grey or BGR"};
  if (rig_.width > 0 && (left.cols != rig_.width || left.rows != rig_.height))
    return Error{"dense stereo: image size " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                 " differs from the rig's " + std::to_string(rig_.width) + "x" + std::to_string(rig_.height)};
  const cv::Mat gl = toGray(left), gr = toGray(right);
  const int nd = params_.num_disparities;
  cv::Mat dl = sgbmPadded(*impl_->sgbm, gl, gr, nd, &impl_->pad_a, &impl_->pad_b, &impl_->raw);
  const int W = gl.cols, H = gl.rows;
  const short invalid = static_cast<short>((0 - 1) * 16);

  if (params_.lr_check) {
    // Right-image disparities: SGBM on the mirrored pair (mirrored right as reference), at full
    // or at half resolution (then scaled to full-resolution columns and disparities).
    const bool full = params_.lr_check_full;
    cv::Mat sl = gl, sr = gr;
    if (!full) {
      cv::resize(gl, sl, cv::Size((W + 1) / 2, (H + 1) / 2), 0, 0, cv::INTER_AREA);
      cv::resize(gr, sr, sl.size(), 0, 0, cv::INTER_AREA);
    }
    cv::Mat fl, fr;
    cv::flip(sl, fl, 1);
    cv::flip(sr, fr, 1);
    cv::Mat dr_f = sgbmPadded(full ? *impl_->sgbm : *impl_->sgbm_half, fr, fl, full ? nd : impl_->nd_half,
                              &impl_->pad_a, &impl_->pad_b, &impl_->raw);
    cv::Mat dr_s;
    cv::flip(dr_f, dr_s, 1);
    cv::Mat dr = dr_s;
    if (!full) {
      // Nearest-neighbour up-sampling; disparities doubled (invalid ones stay negative).
      dr.create(H, W, CV_16S);
      for (int y = 0; y < H; ++y) {
        const short* ps = dr_s.ptr<short>(std::min(y / 2, dr_s.rows - 1));
        short* pd = dr.ptr<short>(y);
        for (int x = 0; x < W; ++x) {
          const short v = ps[std::min(x / 2, dr_s.cols - 1)];
          pd[x] = v > 0 ? static_cast<short>(std::min(2 * v, 32767)) : v;
        }
      }
    }
    const double tol = params_.lr_max_diff + (full ? 0.0 : 1.0);
    const int max_diff16 = static_cast<int>(std::lround(tol * 16));
    for (int y = 0; y < H; ++y) {
      short* pl = dl.ptr<short>(y);
      const short* pr = dr.ptr<short>(y);
      for (int x = 0; x < W; ++x) {
        const int d16 = pl[x];
        if (d16 <= 0) {
          pl[x] = invalid;
          continue;
        }
        const int xr = static_cast<int>(std::lround(x - d16 / 16.0));
        bool ok = false;
        if (xr >= 0 && xr < W) {
          // The right disparity at the matched pixel (or a neighbour, for the rounding) agrees.
          for (int dx = -1; dx <= 1 && !ok; ++dx) {
            const int xx = xr + dx;
            if (xx < 0 || xx >= W) continue;
            const int r16 = pr[xx];
            if (r16 > 0 && std::abs(r16 - d16) <= max_diff16 && std::abs(xx - (x - d16 / 16.0)) <= 1.0) ok = true;
          }
        }
        if (!ok) pl[x] = invalid;
      }
    }
    if (params_.speckle_window > 0)
      cv::filterSpeckles(dl, invalid, params_.speckle_window, params_.speckle_range * 16);
  }

  DenseDepth out;
  out.disparity.create(H, W, CV_32F);
  out.depth.create(H, W, CV_32F);
  const double bf = rig_.bf();
  const float dmin = static_cast<float>(bf / params_.max_depth);
  const float dmax = static_cast<float>(bf / params_.min_depth);
  for (int y = 0; y < H; ++y) {
    const short* p = dl.ptr<short>(y);
    float* od = out.disparity.ptr<float>(y);
    float* oz = out.depth.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      const float d = p[x] / 16.0f;
      if (p[x] > 0 && d >= dmin && d <= dmax && bf > 0) {
        od[x] = d;
        oz[x] = static_cast<float>(bf / d);
      } else {
        od[x] = 0;
        oz[x] = 0;
      }
    }
  }
  return out;
}

DisparityAccuracy disparityAccuracy(const cv::Mat& disparity, const cv::Mat& gt_depth_m, double bf,
                                    double max_disparity, const cv::Mat& ignore) {
  DisparityAccuracy a;
  if (disparity.size() != gt_depth_m.size() || disparity.type() != CV_32F || gt_depth_m.type() != CV_32F) return a;
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) {
      const float z = gt_depth_m.at<float>(y, x);
      if (!(z > 0)) continue;
      if (!ignore.empty() && ignore.at<std::uint8_t>(y, x)) continue;
      const double dg = bf / z;
      if (dg >= max_disparity || dg > x) continue;  // outside the search range or the right image
      ++a.gt_pixels;
      const float d = disparity.at<float>(y, x);
      if (!(d > 0)) continue;
      ++a.estimated;
      const double e = std::abs(d - dg);
      if (e <= 1.0) ++a.within_1px;
      if (e <= 3.0) ++a.within_3px;
    }
  return a;
}

}  // namespace dymslam
