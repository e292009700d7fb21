// Static background map: a hashed world-frame voxel grid (colour averaged, hit counts) fed
// with the static pixels of keyframes, with free-space carving of points the camera sees
// through (ghosts of objects that moved, mislabelled pixels, stereo outliers).
#pragma once

#include <cstdint>
#include <unordered_map>

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/dense_params.h"
#include "dymslam/core/ply_io.h"

namespace dymslam {

class StaticVoxelMap {
 public:
  explicit StaticVoxelMap(const DenseParams& params) : params_(params) {}

  // Fuses the pixels labelled 0 (labels: CV_8U/16U/32S, any non-zero value is not static;
  // empty = all static) with valid depth (CV_32F metres) into the map. bgr: CV_8UC3 or
  // CV_8UC1. Returns the number of fused pixels.
  int integrate(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels, const SE3& T_world_camera,
                const StereoRig& rig);

  // Free-space carving with one keyframe's depth (all pixels, any label): a voxel whose point
  // projects with a disparity above the observed one by more than the margin at every pixel
  // of its 3x3 neighbourhood is voted "seen through"; one observed within the margin gains
  // support. Voxels with >= carve_min_votes votes and votes >= supports are removed.
  // Call before integrate() of the same keyframe. Returns the number removed.
  int carve(const cv::Mat& depth, const SE3& T_world_camera, const StereoRig& rig);

  // carve() then integrate().
  int update(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels, const SE3& T_world_camera,
             const StereoRig& rig) {
    carve(depth, T_world_camera, rig);
    return integrate(depth, bgr, labels, T_world_camera, rig);
  }

  std::size_t size() const { return voxels_.size(); }
  // One point per voxel with support >= min_support (mean position and colour), world frame;
  // min_support < 0: params.map_min_support.
  ColoredCloud cloud(int min_support = -1) const;
  // Approximate memory of the hash map.
  std::size_t memoryBytes() const;
  void clear() { voxels_.clear(); }

 private:
  struct Voxel {
    float sx = 0, sy = 0, sz = 0;        // sum of positions
    std::uint32_t r = 0, g = 0, b = 0;   // sum of colours
    std::uint32_t hits = 0;
    std::uint16_t support = 0;           // keyframes that observed it (creation + consistent views)
    std::uint16_t through = 0;           // keyframes that saw through it
  };
  std::uint64_t key(const Eigen::Vector3f& p) const;

  DenseParams params_;
  std::unordered_map<std::uint64_t, Voxel> voxels_;
};

}  // namespace dymslam
