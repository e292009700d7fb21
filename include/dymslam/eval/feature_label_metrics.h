// Scoring of the run's per-frame feature labels (RUN/feature_labels.txt, see README
// "Outputs") against the ground-truth instance masks: the GT label at each feature's pixel
// (rounded; 255 = ambiguous boundary pixels are left out) against the feature's label.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "dymslam/core/result.h"

namespace dymslam {

struct FeatureLabelRow {
  int frame = 0;
  long track_id = -1;
  double u = 0, v = 0, disparity = -1;
  int label = 0;  // 0 static, k object k, -1 unknown
};

// Rows by frame. A malformed line is an error that names the file and the line.
Result<std::map<int, std::vector<FeatureLabelRow>>> readFeatureLabels(const std::string& path);

// Counts over a run of the stereo-matched features (disparity > 0).
struct FeatureLabelCounts {
  std::map<std::pair<int, int>, long> n;  // (GT label, est label) -> features
  void add(const cv::Mat& gt_mask, const std::vector<FeatureLabelRow>& rows);  // gt_mask CV_32S
  // Of the features labelled est, the share on GT object gt (nullopt: none labelled est).
  std::optional<double> precision(int gt, int est) const;
  // Of the features on GT object gt, the share labelled est (nullopt: none on it).
  std::optional<double> recall(int gt, int est) const;
  // Of the features on the GT static background, the share labelled with any object.
  std::optional<double> staticAsObject() const;
};

}  // namespace dymslam
