// Stereo matching of left features against right features along image rows of a
// rectified pair, with SAD sub-pixel refinement.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/stereo_rig.h"
#include "dymslam/tracking/tracker_params.h"

namespace dymslam {

// For each left keypoint: the sub-pixel right column (u_right), or -1 where no
// match passed the checks (band, disparity range from min/max depth, Hamming
// threshold, ratio test, SAD minimum inside the search window); keypoints without a
// descriptor match get the direct row search (searchDisparitySad) when enabled.
std::vector<float> matchStereo(const cv::Mat& left_gray, const cv::Mat& right_gray,
                               const std::vector<cv::KeyPoint>& kps_left, const cv::Mat& desc_left,
                               const std::vector<cv::KeyPoint>& kps_right, const cv::Mat& desc_right,
                               const StereoRig& rig, const TrackerParams& params,
                               std::vector<char>* direct = nullptr);  // per left keypoint: from the direct search

// Direct search for a left pixel without a descriptor match: zero-mean SAD of the
// (2w+1)^2 patch along the same row of the right image over disparities [d_min, d_max];
// accepted when the minimum is unique (cost < uniqueness * the best cost more than 1 px
// away) and not on the range border; sub-pixel by a parabola. Returns false otherwise.
bool searchDisparitySad(const cv::Mat& left_gray, const cv::Mat& right_gray, int u_left, int v, int d_min, int d_max,
                        int half_window, double uniqueness, float* u_right);

// SAD refinement of one match: searches u_right_guess +- search around the integer
// column, fits a parabola through the minimum. Returns false where the minimum lies
// on the search border or a patch leaves the image.
bool refineDisparitySad(const cv::Mat& left_gray, const cv::Mat& right_gray, int u_left, int v,
                        int u_right_guess, int half_window, int search, float* u_right);

}  // namespace dymslam
