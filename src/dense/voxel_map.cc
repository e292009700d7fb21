#include "dymslam/dense/voxel_map.h"

#include <algorithm>
#include <cmath>

#include "fusion_util.h"

namespace dymslam {

std::uint64_t StaticVoxelMap::key(const Eigen::Vector3f& p) const {
  const float inv = static_cast<float>(1.0 / params_.voxel_size);
  auto q = [&](float v) {
    const std::int64_t i = static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20);
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(i, 0, (1 << 21) - 1));
  };
  return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

int StaticVoxelMap::integrate(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels,
                              const SE3& T_world_camera, const StereoRig& rig) {
  if (depth.empty() || depth.type() != CV_32F) return 0;
  if (!bgr.empty() && bgr.size() != depth.size()) return 0;
  if (!labels.empty() && labels.size() != depth.size()) return 0;
  const cv::Mat lab = dense_detail::labels32(labels, depth.size());
  const cv::Mat mask = dense_detail::fusionMask(lab, 0, depth, rig, params_.label_border, params_.fuse_max_depth,
                                                params_.depth_edge_disparity);
  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_world_camera.translation().cast<float>();
  const float ifx = 1.f / rig.fx, ify = 1.f / rig.fy, cx = rig.cx, cy = rig.cy;
  const int st = params_.fuse_stride;
  int fused = 0;
  for (int y = 0; y < depth.rows; y += st) {
    const float* z = depth.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; x += st) {
      if (!m[x]) continue;
      const Eigen::Vector3f pc((x - cx) * z[x] * ifx, (y - cy) * z[x] * ify, z[x]);
      const Eigen::Vector3f pw = R * pc + t;
      Voxel& v = voxels_[key(pw)];
      if (v.hits == 0) v.support = 1;
      if (v.hits >= 4096) continue;  // the mean is settled; keeps the float sums precise
      v.sx += pw.x();
      v.sy += pw.y();
      v.sz += pw.z();
      if (bgr.empty()) {
        v.r += 128, v.g += 128, v.b += 128;
      } else if (bgr.channels() == 3) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        v.b += c[0], v.g += c[1], v.r += c[2];
      } else {
        const std::uint8_t c = bgr.at<std::uint8_t>(y, x);
        v.b += c, v.g += c, v.r += c;
      }
      ++v.hits;
      ++fused;
    }
  }
  return fused;
}

int StaticVoxelMap::carve(const cv::Mat& depth, const SE3& T_world_camera, const StereoRig& rig) {
  if (depth.empty() || depth.type() != CV_32F || voxels_.empty()) return 0;
  const SE3 T_cw = T_world_camera.inverse();
  const Eigen::Matrix3f R = T_cw.linear().cast<float>();
  const Eigen::Vector3f t = T_cw.translation().cast<float>();
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy, bf = rig.bf();
  const float margin = static_cast<float>(params_.carve_margin_disparity);
  const int W = depth.cols, H = depth.rows;
  int removed = 0;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    Voxel& v = it->second;
    const float inv_n = 1.f / v.hits;
    const Eigen::Vector3f pc = R * Eigen::Vector3f(v.sx * inv_n, v.sy * inv_n, v.sz * inv_n) + t;
    if (pc.z() <= params_.min_depth) {
      ++it;
      continue;
    }
    const int u = static_cast<int>(std::lround(fx * pc.x() / pc.z() + cx));
    const int w = static_cast<int>(std::lround(fy * pc.y() / pc.z() + cy));
    if (u < 1 || u >= W - 1 || w < 1 || w >= H - 1) {
      ++it;
      continue;
    }
    const float d_map = bf / pc.z();
    float max_obs = 0;
    bool all_valid = true;
    for (int dy = -1; dy <= 1 && all_valid; ++dy) {
      const float* row = depth.ptr<float>(w + dy);
      for (int dx = -1; dx <= 1; ++dx) {
        const float z = row[u + dx];
        if (!(z > 0)) {
          all_valid = false;
          break;
        }
        max_obs = std::max(max_obs, bf / z);
      }
    }
    const float zc = depth.ptr<float>(w)[u];
    if (all_valid && max_obs < d_map - margin) {
      if (v.through < 0xffff) ++v.through;
      if (v.through >= params_.carve_min_votes && v.through >= v.support) {
        it = voxels_.erase(it);
        ++removed;
        continue;
      }
    } else if (zc > 0 && std::abs(bf / zc - d_map) <= margin) {
      if (v.support < 0xffff) ++v.support;
    }
    ++it;
  }
  return removed;
}

ColoredCloud StaticVoxelMap::cloud(int min_support) const {
  if (min_support < 0) min_support = params_.map_min_support;
  ColoredCloud c;
  c.xyz.reserve(voxels_.size());
  c.rgb.reserve(voxels_.size());
  for (const auto& kv : voxels_) {
    const Voxel& v = kv.second;
    if (v.support < min_support) continue;
    const float n = static_cast<float>(v.hits);
    c.xyz.emplace_back(v.sx / n, v.sy / n, v.sz / n);
    c.rgb.push_back({static_cast<std::uint8_t>(v.r / v.hits), static_cast<std::uint8_t>(v.g / v.hits),
                     static_cast<std::uint8_t>(v.b / v.hits)});
  }
  return c;
}

std::size_t StaticVoxelMap::memoryBytes() const {
  // Node: key + voxel + next pointer + cached hash; plus the bucket array.
  const std::size_t node = sizeof(std::uint64_t) + sizeof(Voxel) + 2 * sizeof(void*);
  return voxels_.size() * node + voxels_.bucket_count() * sizeof(void*);
}

}  // namespace dymslam
