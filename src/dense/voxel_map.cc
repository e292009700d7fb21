#include "dymslam/dense/voxel_map.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "fusion_util.h"

namespace dymslam {

void StaticVoxelMap::voxelIndex(const Eigen::Vector3f& p, std::uint64_t* block_key, std::uint16_t* local) const {
  const float inv = static_cast<float>(1.0 / params_.voxel_size);
  auto q = [&](float v) {
    const std::int64_t i = static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20);
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(i, 0, (1 << 21) - 1));
  };
  const std::uint64_t x = q(p.x()), y = q(p.y()), z = q(p.z());
  constexpr std::uint64_t lm = (1u << kBlockShift) - 1;
  *block_key = ((x >> kBlockShift) << 42) | ((y >> kBlockShift) << 21) | (z >> kBlockShift);
  *local = static_cast<std::uint16_t>(((x & lm) << (2 * kBlockShift)) | ((y & lm) << kBlockShift) | (z & lm));
}

bool StaticVoxelMap::blockOutside(std::uint64_t bk, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                                  const StereoRig& rig, int W, int H, float z_far) const {
  constexpr std::int64_t m = (1 << 21) - 1, bm = m >> kBlockShift;
  const std::int64_t b[3] = {static_cast<std::int64_t>((bk >> 42) & m), static_cast<std::int64_t>((bk >> 21) & m),
                             static_cast<std::int64_t>(bk & m)};
  // Blocks at the clamped ends of the key range may hold voxels anywhere: always visited.
  for (std::int64_t v : b)
    if (v == 0 || v >= bm) return false;
  const double vs = params_.voxel_size, n = 1 << kBlockShift, slack = 0.5 * vs;
  Eigen::Vector3f lo, hi;
  for (int i = 0; i < 3; ++i) {
    lo[i] = static_cast<float>((b[i] * n - (1 << 20)) * vs - slack);
    hi[i] = static_cast<float>(((b[i] + 1) * n - (1 << 20)) * vs + slack);
  }
  float zmin = FLT_MAX, zmax = -FLT_MAX, umin = FLT_MAX, umax = -FLT_MAX, vmin = FLT_MAX, vmax = -FLT_MAX;
  bool all_front = true;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f pw((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const Eigen::Vector3f pc = R * pw + t;
    zmin = std::min(zmin, pc.z());
    zmax = std::max(zmax, pc.z());
    if (pc.z() <= 1e-3f) {
      all_front = false;
      continue;
    }
    const float u = rig.fx * pc.x() / pc.z() + rig.cx, v = rig.fy * pc.y() / pc.z() + rig.cy;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  if (zmax <= params_.min_depth || zmin > z_far) return true;
  if (!all_front) return false;  // straddles the camera plane: visited
  // All corners in front: the box's image is the convex hull of the corners' images.
  return umax < 0.f || umin > W - 1.f || vmax < 0.f || vmin > H - 1.f;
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
  std::uint64_t block_key = 0;
  Block* block = nullptr;
  for (int y = 0; y < depth.rows; y += st) {
    const float* z = depth.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; x += st) {
      if (!m[x]) continue;
      const Eigen::Vector3f pc((x - cx) * z[x] * ifx, (y - cy) * z[x] * ify, z[x]);
      const Eigen::Vector3f pw = R * pc + t;
      std::uint64_t bk;
      std::uint16_t local;
      voxelIndex(pw, &bk, &local);
      if (!block || bk != block_key) {  // neighbouring pixels mostly share a block
        auto [it, created] = blocks_.try_emplace(bk);
        block = &it->second;
        block_key = bk;
        if (created) block->slot.assign(kBlockVoxels, 0);
      }
      std::uint16_t& slot = block->slot[local];
      if (slot == 0) {
        Voxel nv;
        nv.local = local;
        nv.support = 1;
        block->voxels.push_back(nv);
        slot = static_cast<std::uint16_t>(block->voxels.size());
        ++count_;
      }
      Voxel& v = block->voxels[slot - 1];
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

bool StaticVoxelMap::carveVoxel(Voxel& v, const cv::Mat& depth, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                                const StereoRig& rig, float margin) const {
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy, bf = rig.bf();
  const int W = depth.cols, H = depth.rows;
  const float inv_n = 1.f / v.hits;
  const Eigen::Vector3f pc = R * Eigen::Vector3f(v.sx * inv_n, v.sy * inv_n, v.sz * inv_n) + t;
  if (pc.z() <= params_.min_depth) return false;
  const int u = static_cast<int>(std::lround(fx * pc.x() / pc.z() + cx));
  const int w = static_cast<int>(std::lround(fy * pc.y() / pc.z() + cy));
  if (u < 1 || u >= W - 1 || w < 1 || w >= H - 1) return false;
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
    return v.through >= params_.carve_min_votes && v.through >= v.support;
  }
  if (zc > 0 && std::abs(bf / zc - d_map) <= margin) {
    if (v.support < 0xffff) ++v.support;
  }
  return false;
}

int StaticVoxelMap::carve(const cv::Mat& depth, const SE3& T_world_camera, const StereoRig& rig) {
  if (depth.empty() || depth.type() != CV_32F || count_ == 0) return 0;
  const SE3 T_cw = T_world_camera.inverse();
  const Eigen::Matrix3f R = T_cw.linear().cast<float>();
  const Eigen::Vector3f t = T_cw.translation().cast<float>();
  const float bf = rig.bf();
  const float margin = static_cast<float>(params_.carve_margin_disparity);
  const int W = depth.cols, H = depth.rows;
  // Far bound: a voxel is carved or supported only if its disparity is at least the smallest
  // observed one minus the margin.
  float d_obs_min = FLT_MAX;
  for (int y = 0; y < H; ++y) {
    const float* row = depth.ptr<float>(y);
    for (int x = 0; x < W; ++x)
      if (row[x] > 0) d_obs_min = std::min(d_obs_min, bf / row[x]);
  }
  if (d_obs_min == FLT_MAX) return 0;  // nothing observed
  const float d_lo = d_obs_min - margin;
  const float z_far = d_lo > 0 ? bf / d_lo : FLT_MAX;
  int removed = 0;
  for (auto bit = blocks_.begin(); bit != blocks_.end();) {
    if (blockOutside(bit->first, R, t, rig, W, H, z_far)) {
      ++bit;
      continue;
    }
    Block& blk = bit->second;
    for (std::size_t e = 0; e < blk.voxels.size();) {
      if (carveVoxel(blk.voxels[e], depth, R, t, rig, margin)) {
        blk.slot[blk.voxels[e].local] = 0;
        if (e + 1 < blk.voxels.size()) {
          blk.voxels[e] = blk.voxels.back();
          blk.slot[blk.voxels[e].local] = static_cast<std::uint16_t>(e + 1);
        }
        blk.voxels.pop_back();
        --count_;
        ++removed;
        continue;
      }
      ++e;
    }
    if (blk.voxels.empty()) {
      bit = blocks_.erase(bit);
    } else {
      ++bit;
    }
  }
  return removed;
}

ColoredCloud StaticVoxelMap::cloud(int min_support) const {
  if (min_support < 0) min_support = params_.map_min_support;
  ColoredCloud c;
  c.xyz.reserve(count_);
  c.rgb.reserve(count_);
  for (const auto& kv : blocks_)
    for (const Voxel& v : kv.second.voxels) {
      if (v.support < min_support) continue;
      const float n = static_cast<float>(v.hits);
      c.xyz.emplace_back(v.sx / n, v.sy / n, v.sz / n);
      c.rgb.push_back({static_cast<std::uint8_t>(v.r / v.hits), static_cast<std::uint8_t>(v.g / v.hits),
                       static_cast<std::uint8_t>(v.b / v.hits)});
    }
  return c;
}

std::size_t StaticVoxelMap::memoryBytes() const {
  // Per block: hash node (key, block, next pointer, cached hash), slot table, voxel array.
  std::size_t bytes = blocks_.bucket_count() * sizeof(void*);
  for (const auto& kv : blocks_)
    bytes += sizeof(std::uint64_t) + sizeof(Block) + 2 * sizeof(void*) +
             kv.second.slot.capacity() * sizeof(std::uint16_t) + kv.second.voxels.capacity() * sizeof(Voxel);
  return bytes;
}

}  // namespace dymslam
