// Instance-mask scoring. Ground-truth masks: 8-bit, 0 static, k object k,
// 255 ambiguous (ignored: such pixels count for neither mask). Estimated
// masks: 8- or 16-bit label images, 0 static, k = estimated object k.
#pragma once

#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <utility>

#include "dymslam/core/result.h"

namespace dymslam {

constexpr int kGtMaskIgnore = 255;

// Reads a label image (8/16-bit, 1 channel) as CV_32S.
Result<cv::Mat> readLabelImage(const std::string& path);

// IoU of (gt == gt_label) and (est == est_label) over the pixels where gt is
// not 255; nullopt when the union is empty. Masks must have the same size
// (CV_32S, or anything convertible).
std::optional<double> maskIoU(const cv::Mat& gt, int gt_label, const cv::Mat& est, int est_label);

// Pixel counts accumulated over a run (ignoring gt == 255 pixels).
struct MaskOverlap {
  std::map<std::pair<int, int>, long> intersection;  // (gt label, est label) -> pixels
  std::map<int, long> gt_area;                       // gt label (>0) -> pixels
  std::map<int, long> est_area;                      // est label (>0) -> pixels

  void add(const cv::Mat& gt, const cv::Mat& est);
  // Run-level IoU of gt label g and est label e (0 if either is absent).
  double iou(int g, int e) const;
};

}  // namespace dymslam
