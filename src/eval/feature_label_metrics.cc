#include "dymslam/eval/feature_label_metrics.h"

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

namespace {

// Of the counted features (GT label, est label) that `in` selects, the share `hit` selects.
template <class In, class Hit>
std::optional<double> share(const std::map<std::pair<int, int>, long>& n, In in, Hit hit) {
  long all = 0, hits = 0;
  for (const auto& [k, c] : n)
    if (in(k.first, k.second)) {
      all += c;
      if (hit(k.first, k.second)) hits += c;
    }
  if (all == 0) return std::nullopt;
  return static_cast<double>(hits) / all;
}

}  // namespace

std::optional<double> FeatureLabelCounts::precision(int gt, int est) const {
  return share(n, [&](int, int e) { return e == est; }, [&](int g, int) { return g == gt; });
}

std::optional<double> FeatureLabelCounts::recall(int gt, int est) const {
  return share(n, [&](int g, int) { return g == gt; }, [&](int, int e) { return e == est; });
}

std::optional<double> FeatureLabelCounts::staticAsObject() const {
  return share(n, [](int g, int) { return g == 0; }, [](int, int e) { return e > 0; });
}

}  // namespace dymslam
