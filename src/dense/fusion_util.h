// Internal: which pixels of a keyframe are fused into a map.
#pragma once

#include <opencv2/core.hpp>

#include "dymslam/core/stereo_rig.h"

namespace dymslam::dense_detail {

// CV_32S copy of a label image (CV_8U/CV_16U/CV_32S); empty -> all zeros of `size`.
cv::Mat labels32(const cv::Mat& labels, cv::Size size);

// CV_8U mask of pixels to fuse for `label`: the pixel has that label, no other label within
// `border` px, depth in (0, max_depth], and no 4-neighbour whose disparity differs by more
// than `edge_disparity` (flying pixels at depth edges).
cv::Mat fusionMask(const cv::Mat& labels32, int label, const cv::Mat& depth, const StereoRig& rig, int border,
                   double max_depth, double edge_disparity);

}  // namespace dymslam::dense_detail
