#include "dymslam/eval/feature_label_metrics.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "dymslam/eval/mask_metrics.h"

namespace dymslam {

Result<std::map<int, std::vector<FeatureLabelRow>>> readFeatureLabels(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"cannot open '" + path + "'"};
  std::map<int, std::vector<FeatureLabelRow>> out;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    FeatureLabelRow r;
    if (!(s >> r.frame >> r.track_id >> r.u >> r.v >> r.disparity >> r.label) || r.frame < 0)
      return Error{"'" + path + "' line " + std::to_string(line_no) + ": expected 'frame track_id u v disparity label'"};
    out[r.frame].push_back(r);
  }
  return out;
}

void FeatureLabelCounts::add(const cv::Mat& gt, const std::vector<FeatureLabelRow>& rows) {
  for (const FeatureLabelRow& r : rows) {
    if (r.disparity <= 0) continue;
    const int u = static_cast<int>(std::lround(r.u)), v = static_cast<int>(std::lround(r.v));
    if (u < 0 || v < 0 || u >= gt.cols || v >= gt.rows) continue;
    const int g = gt.at<int>(v, u);
    if (g == kGtMaskIgnore) continue;
    ++n[{g, r.label}];
  }
}

std::optional<double> FeatureLabelCounts::precision(int gt, int est) const {
  long all = 0, hit = 0;
  for (const auto& [k, c] : n)
    if (k.second == est) {
      all += c;
      if (k.first == gt) hit += c;
    }
  if (all == 0) return std::nullopt;
  return static_cast<double>(hit) / all;
}

std::optional<double> FeatureLabelCounts::recall(int gt, int est) const {
  long all = 0, hit = 0;
  for (const auto& [k, c] : n)
    if (k.first == gt) {
      all += c;
      if (k.second == est) hit += c;
    }
  if (all == 0) return std::nullopt;
  return static_cast<double>(hit) / all;
}

std::optional<double> FeatureLabelCounts::staticAsObject() const {
  long all = 0, obj = 0;
  for (const auto& [k, c] : n)
    if (k.first == 0) {
      all += c;
      if (k.second > 0) obj += c;
    }
  if (all == 0) return std::nullopt;
  return static_cast<double>(obj) / all;
}

}  // namespace dymslam
