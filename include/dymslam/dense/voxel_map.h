// Static background map: a hashed world-frame voxel grid (colour averaged, hit counts) fed
// with the static pixels of keyframes, with free-space carving of points the camera sees
// through (ghosts of objects that moved, mislabelled pixels, stereo outliers). Voxels are kept
// in hashed blocks of 16^3 so that carving visits only the blocks in view.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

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
  // Only the voxels of blocks (16^3 voxels) whose box can project into the image within the
  // keyframe's disparity range are visited. Call before integrate() of the same keyframe.
  // Returns the number removed.
  int carve(const cv::Mat& depth, const SE3& T_world_camera, const StereoRig& rig);

  // carve() then integrate().
  int update(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels, const SE3& T_world_camera,
             const StereoRig& rig) {
    carve(depth, T_world_camera, rig);
    return integrate(depth, bgr, labels, T_world_camera, rig);
  }

  std::size_t size() const { return count_; }
  // One point per voxel with support >= min_support (mean position and colour), world frame;
  // min_support < 0: params.map_min_support.
  ColoredCloud cloud(int min_support = -1) const;
  // Approximate memory of the blocks.
  std::size_t memoryBytes() const;
  void clear() {
    blocks_.clear();
    count_ = 0;
  }

 private:
  struct Voxel {
    float sx = 0, sy = 0, sz = 0;        // sum of positions
    std::uint32_t r = 0, g = 0, b = 0;   // sum of colours
    std::uint16_t hits = 0;              // at most kMaxHits
    std::uint16_t local = 0;             // index inside its block
    std::uint16_t support = 0;           // keyframes that observed it (creation + consistent views)
    std::uint16_t through = 0;           // keyframes that saw through it
  };
  static constexpr int kBlockShift = 4;  // blocks of 16^3 voxels
  static constexpr int kBlockVoxels = 1 << (3 * kBlockShift);
  // A block's voxels, densely stored; slot[local] = index in voxels + 1 (0: none).
  struct Block {
    std::vector<Voxel> voxels;
    std::vector<std::uint16_t> slot;
  };
  // Voxel indices (21 bits per axis, offset) of a world point; block key and local index.
  void voxelIndex(const Eigen::Vector3f& p, std::uint64_t* block_key, std::uint16_t* local) const;
  // True when no voxel of the block can be carved or supported by a view with camera pose
  // (R, t) = T_camera_world: the block's box lies outside the image, nearer than min_depth, or
  // farther than z_far (no observed disparity within the margin of the map's).
  bool blockOutside(std::uint64_t block_key, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                    const StereoRig& rig, int W, int H, float z_far) const;
  // One voxel's vote of carve(); true when it is to be removed.
  bool carveVoxel(Voxel& v, const cv::Mat& depth, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                  const StereoRig& rig, float margin) const;

  DenseParams params_;
  std::unordered_map<std::uint64_t, Block> blocks_;
  std::size_t count_ = 0;
};

}  // namespace dymslam
