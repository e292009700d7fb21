#include "dymslam/eval/mask_metrics.h"

#include <opencv2/imgcodecs.hpp>

namespace dymslam {

namespace {
cv::Mat asInt(const cv::Mat& m) {
  if (m.type() == CV_32S) return m;
  cv::Mat out;
  m.convertTo(out, CV_32S);
  return out;
}
}  // namespace

Result<cv::Mat> readLabelImage(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) return Error{"cannot read label image '" + path + "'"};
  if (m.channels() != 1)
    return Error{"label image '" + path + "' has " + std::to_string(m.channels()) + " channels, expected 1"};
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    return Error{"label image '" + path + "' is not 8- or 16-bit"};
  return asInt(m);
}

std::optional<double> maskIoU(const cv::Mat& gt_in, int gt_label, const cv::Mat& est_in, int est_label) {
  const cv::Mat gt = asInt(gt_in), est = asInt(est_in);
  if (gt.size() != est.size()) return std::nullopt;
  long inter = 0, uni = 0;
  for (int r = 0; r < gt.rows; ++r) {
    const int* g = gt.ptr<int>(r);
    const int* e = est.ptr<int>(r);
    for (int c = 0; c < gt.cols; ++c) {
      if (g[c] == kGtMaskIgnore) continue;
      const bool a = g[c] == gt_label, b = e[c] == est_label;
      inter += a && b;
      uni += a || b;
    }
  }
  if (uni == 0) return std::nullopt;
  return static_cast<double>(inter) / static_cast<double>(uni);
}

void MaskOverlap::add(const cv::Mat& gt_in, const cv::Mat& est_in) {
  const cv::Mat gt = asInt(gt_in), est = asInt(est_in);
  if (gt.size() != est.size()) return;
  for (int r = 0; r < gt.rows; ++r) {
    const int* g = gt.ptr<int>(r);
    const int* e = est.ptr<int>(r);
    for (int c = 0; c < gt.cols; ++c) {
      if (g[c] == kGtMaskIgnore) continue;
      if (g[c] > 0) ++gt_area[g[c]];
      if (e[c] > 0) ++est_area[e[c]];
      if (g[c] > 0 && e[c] > 0) ++intersection[{g[c], e[c]}];
    }
  }
}

double MaskOverlap::iou(int g, int e) const {
  auto it = intersection.find({g, e});
  if (it == intersection.end()) return 0.0;
  const long ga = gt_area.count(g) ? gt_area.at(g) : 0;
  const long ea = est_area.count(e) ? est_area.at(e) : 0;
  const long uni = ga + ea - it->second;
  return uni > 0 ? static_cast<double>(it->second) / uni : 0.0;
}

}  // namespace dymslam
