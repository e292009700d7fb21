// 4D export helpers: label masks as PNG, label propagation to non-keyframes, and the whole
// scene (static map + every object model placed by its pose) at one instant.
#pragma once

#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"
#include "dymslam/core/ply_io.h"

namespace dymslam {

// Writes a label image (CV_32S/CV_16U/CV_8U, values >= 0) as PNG: 8-bit when every id is
// below 255, else 16-bit. Atomic; the error names the file.
Status writeMaskPng(const std::string& path, const cv::Mat& labels);

// The static map plus each object's model (object frame) placed by T_world_object at the
// chosen instant; world frame. Objects missing from `poses` are left out.
ColoredCloud sceneAt(const ColoredCloud& static_map, const std::map<int, const ColoredCloud*>& object_models,
                     const std::map<int, SE3>& T_world_object);

// sceneAt() written as binary PLY.
Status writeScenePly(const std::string& path, const ColoredCloud& static_map,
                     const std::map<int, const ColoredCloud*>& object_models, const std::map<int, SE3>& T_world_object);

}  // namespace dymslam
