// Photometric motion check of superpixel labels. Each superpixel's pixels with depth are
// moved into an earlier frame under every motion model (the static world's and each
// object's egocentric motion) and compared with that frame's image. A superpixel whose own
// label's model explains it clearly worse than another model's takes that label: parts of an
// object without features (its top, a plain face) move with it, the floor next to it does not.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/slic.h"
#include "dymslam/tracking/direct_alignment.h"  // motionCheckImage, refineMotionPhotometric

namespace dymslam {

// One motion model: the transform taking a point of the current camera frame to where the
// model puts it in the earlier frame's camera (static: T_prevcam_world * T_world_cam).
// `region`: where the model may take superpixels (their centroid inside it); empty: anywhere.
struct MotionModelWarp {
  int label = 0;
  SE3 T_prev_cur = SE3::Identity();
  cv::Rect region;
};

struct MotionCheckOptions {
  int stride = 2;            // every n-th pixel in x and y
  float truncate = 30.0f;    // per-pixel |intensity difference| cap (8-bit grey levels)
  int min_pixels = 12;       // superpixels with fewer landing samples are not judged
  double ratio = 0.7;        // relabel only if best cost < ratio * own label's cost ...
  double min_gain = 3.0;     // ... and lower by at least this many grey levels
};

// costs[s][m]: the mean truncated |I_cur(p) - I_prev(warp_m(p))| (bilinear) over superpixel s's
// sampled pixels with depth that land inside the earlier image; -1 when fewer than
// min_pixels land. grey images from motionCheckImage; depth CV_32F metres (0 = none).
std::vector<std::vector<float>> superpixelWarpCosts(const Superpixels& sp, const cv::Mat& grey_cur,
                                                    const cv::Mat& depth, const cv::Mat& grey_prev,
                                                    const StereoRig& rig, const std::vector<MotionModelWarp>& models,
                                                    const MotionCheckOptions& opt);

// Relabels superpixels by the costs (see the header comment); superpixels whose label has no
// model, or with no cost for it, keep their label. Returns the number relabelled.
int relabelByMotion(const Superpixels& sp, const std::vector<std::vector<float>>& costs,
                    const std::vector<MotionModelWarp>& models, const MotionCheckOptions& opt,
                    std::vector<int>* sp_labels);

}  // namespace dymslam
