#include "fusion_util.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace dymslam::dense_detail {

cv::Mat labels32(const cv::Mat& labels, cv::Size size) {
  if (labels.empty()) return cv::Mat(size, CV_32S, cv::Scalar(0));
  cv::Mat out;
  labels.convertTo(out, CV_32S);
  return out;
}

cv::Mat fusionMask(const cv::Mat& labels32, int label, const cv::Mat& depth, const StereoRig& rig, int border,
                   double max_depth, double edge_disparity) {
  const int W = depth.cols, H = depth.rows;
  cv::Mat other = (labels32 != label);
  if (border > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * border + 1, 2 * border + 1));
    cv::dilate(other, other, k);
  }
  cv::Mat mask(H, W, CV_8U, cv::Scalar(0));
  const float bf = static_cast<float>(rig.bf());
  const float edge = static_cast<float>(edge_disparity);
  auto disp = [&](int x, int y) {
    const float z = depth.ptr<float>(y)[x];
    return z > 0 ? bf / z : -1.f;
  };
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* o = other.ptr<std::uint8_t>(y);
    const float* z = depth.ptr<float>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      if (o[x] || !(z[x] > 0) || z[x] > max_depth) continue;
      const float d = bf / z[x];
      bool ok = true;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int n = 0; n < 4 && ok; ++n) {
        if (nx[n] < 0 || nx[n] >= W || ny[n] < 0 || ny[n] >= H) continue;
        const float dn = disp(nx[n], ny[n]);
        if (dn < 0 || std::abs(dn - d) > edge) ok = false;
      }
      if (ok) m[x] = 255;
    }
  }
  return mask;
}

}  // namespace dymslam::dense_detail
