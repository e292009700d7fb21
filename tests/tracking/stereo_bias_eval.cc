// Measurement (not a test): the sub-pixel disparity of the sparse stereo matcher on a real pair
// with ground truth, KITTI 2015 frame 000046 (disp_occ_0: uint16 / 256, 0 = unknown), beside
// OpenCV's SGBM on the same pair. A sub-pixel fit that locks towards whole pixels shows in the
// histogram of the fractional parts of the estimates; a global bias scales every depth (a path
// 0.5 % too long is about -0.13 px at 25 px).
// Usage: stereo_bias_eval [KITTI2015_DIR]   (default ../shared/data/real/kitti2015_000046)
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/features.h"
#include "dymslam/tracking/stereo_matcher.h"

namespace dymslam {

struct BiasFigures {
  int n = 0;
  double mean = 0, median_abs = 0;
  std::array<double, 4> by_quarter{};  // mean signed error by the fractional part of the estimate
  std::array<int, 4> count_quarter{};
  std::array<int, 10> fraction_hist{};  // estimated disparities by their fractional part (tenths)
};

BiasFigures measure(const std::string& dir) {
  const cv::Mat left = cv::imread(dir + "/image_2/000046_10.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "/image_3/000046_10.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt16 = cv::imread(dir + "/disp_occ_0/000046_10.png", cv::IMREAD_UNCHANGED);
  BiasFigures b;
  if (left.empty() || right.empty() || gt16.empty() || gt16.type() != CV_16UC1 || left.size() != gt16.size() ||
      right.size() != left.size()) {
    std::fprintf(stderr, "stereo_bias_eval: %s: expected image_2, image_3 and disp_occ_0 (16-bit) 000046_10.png of one size\n",
                 dir.c_str());
    b.n = -1;
    return b;
  }
  TrackerParams tp;
  tp.n_features = 3000;
  StereoRig rig;  // KITTI colour cameras: fx ~ 721, baseline ~ 0.54 m (the search range only)
  rig.fx = rig.fy = 721.5;
  rig.cx = left.cols / 2.0;
  rig.cy = left.rows / 2.0;
  rig.width = left.cols;
  rig.height = left.rows;
  rig.baseline = 0.54;
  FeatureExtractor fe(tp);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  fe.extract(left, &kl, &dl);
  fe.extract(right, &kr, &dr);
  const std::vector<float> ur = matchStereo(left, right, kl, dl, kr, dr, rig, tp);
  std::vector<double> errs;
  {  // reference: SGBM on the same pair against the same truth, by disparity
    auto sg = cv::StereoSGBM::create(0, 128, 5, 200, 800, -1, 63, 10, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
    cv::Mat d16;
    sg->compute(left, right, d16);
    double sum = 0, bs[8] = {0};
    int n = 0, bn[8] = {0};
    std::vector<double> ab;
    for (int y = 0; y < gt16.rows; ++y)
      for (int x = 128; x < gt16.cols; ++x) {  // (columns with the whole search range)
        const std::uint16_t g = gt16.at<std::uint16_t>(y, x);
        const short d = d16.at<short>(y, x);
        if (g == 0 || d <= 0) continue;
        const double e = d / 16.0 - g / 256.0;
        if (std::abs(e) > 2) continue;
        sum += e;
        ++n;
        ab.push_back(std::abs(e));
        const int k = std::min(7, static_cast<int>(g / 256.0 / 10));
        bs[k] += e;
        ++bn[k];
      }
    if (!ab.empty()) {
      std::nth_element(ab.begin(), ab.begin() + ab.size() / 2, ab.end());
      std::printf("SGBM (reference): %d px with truth, mean signed error %+.3f px, median |error| %.3f px\n", n,
                  sum / n, ab[ab.size() / 2]);
      for (int k = 0; k < 8; ++k)
        if (bn[k]) std::printf("  truth %2d-%2d px: mean signed %+.3f (%d px)\n", 10 * k, 10 * k + 10, bs[k] / bn[k], bn[k]);
    }
  }
  for (std::size_t i = 0; i < kl.size(); ++i) {
    if (ur[i] < 0) continue;
    const int x = static_cast<int>(std::lround(kl[i].pt.x)), y = static_cast<int>(std::lround(kl[i].pt.y));
    // the truth at the keypoint's pixel (the keypoints are on whole pixels)
    if (x >= gt16.cols || y >= gt16.rows || gt16.at<std::uint16_t>(y, x) == 0) continue;
    const double truth = gt16.at<std::uint16_t>(y, x) / 256.0;
    const double est = kl[i].pt.x - ur[i];
    const double e = est - truth;
    if (std::abs(e) > 2.0) continue;  // a wrong match, not sub-pixel error
    errs.push_back(e);
    b.mean += e;
    // the fractional part of the matched (integer-patch) disparity: the fit's offset
    const double frac = est - std::floor(est);
    const int q = std::min(3, static_cast<int>(frac * 4));
    b.by_quarter[q] += e;
    ++b.count_quarter[q];
    ++b.fraction_hist[std::min(9, static_cast<int>(frac * 10))];
  }
  b.n = static_cast<int>(errs.size());
  if (b.n > 0) b.mean /= b.n;
  for (int q = 0; q < 4; ++q)
    if (b.count_quarter[q] > 0) b.by_quarter[q] /= b.count_quarter[q];
  for (double& e : errs) e = std::abs(e);
  if (!errs.empty()) {
    std::nth_element(errs.begin(), errs.begin() + errs.size() / 2, errs.end());
    b.median_abs = errs[errs.size() / 2];
  }
  return b;
}

}  // namespace dymslam

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : std::string(DYMSLAM_SHARED_DATA) + "/real/kitti2015_000046";
  const dymslam::BiasFigures b = dymslam::measure(dir);
  if (b.n < 0) return 1;
  std::printf("sparse matcher: %d matched features with truth, mean signed error %+.3f px, median |error| %.3f px\n",
              b.n, b.mean, b.median_abs);
  std::printf("  mean signed error by fractional part of the estimate: [0,.25) %+.3f (%d)  [.25,.5) %+.3f (%d)  "
              "[.5,.75) %+.3f (%d)  [.75,1) %+.3f (%d)\n",
              b.by_quarter[0], b.count_quarter[0], b.by_quarter[1], b.count_quarter[1], b.by_quarter[2],
              b.count_quarter[2], b.by_quarter[3], b.count_quarter[3]);
  std::printf("  fractional parts of the estimates, tenths (flat without pixel locking):");
  for (int k : b.fraction_hist) std::printf(" %d", k);
  std::printf("\n");
  return 0;
}

