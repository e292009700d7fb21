#include "dymslam/dense/object_model.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "fusion_util.h"

namespace dymslam {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

Cloud::Ptr voxelFilter(const Cloud::Ptr& in, float leaf) {
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZRGB> vg;
  vg.setInputCloud(in);
  vg.setLeafSize(leaf, leaf, leaf);
  vg.setDownsampleAllData(true);  // colours averaged too
  vg.filter(*out);
  return out;
}

// Statistical outlier removal (PCL semantics: a point's score is the mean distance to its k
// nearest other points; kept when the score <= mean + std_mul * stddev of all scores) with an
// exact k-NN search on a hash grid: the cube of cells around a point grows ring by ring until the
// k-th distance is certain (no unvisited cell can hold a nearer point). Much faster than a
// kd-tree on these voxel-filtered clouds.
Cloud::Ptr statisticalOutlierRemoval(const Cloud::Ptr& in, int k, double std_mul, float cell) {
  const std::size_t n = in->size();
  auto cellOf = [&](float v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  auto cellKey = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::int64_t m = (1 << 21) - 1;
    return (static_cast<std::uint64_t>((x + (1 << 20)) & m) << 42) |
           (static_cast<std::uint64_t>((y + (1 << 20)) & m) << 21) | static_cast<std::uint64_t>((z + (1 << 20)) & m);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  grid.reserve(n);
  std::int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  std::vector<std::array<std::int64_t, 3>> cells(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& q = in->points[i];
    cells[i] = {cellOf(q.x), cellOf(q.y), cellOf(q.z)};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], cells[i][a]), hi[a] = std::max(hi[a], cells[i][a]);
    grid[cellKey(cells[i][0], cells[i][1], cells[i][2])].push_back(static_cast<int>(i));
  }
  constexpr std::int64_t kMaxRing = 4;  // beyond: brute force (cheaper than huge rings)
  const std::int64_t max_r = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) + 1;
  std::vector<double> score(n, 0.0);
  std::vector<float> heap;  // max-heap of the k smallest squared distances
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = in->points[i];
    const auto& c = cells[i];
    heap.clear();
    auto offer = [&](int j) {
      if (j == static_cast<int>(i)) return;
      const auto& q = in->points[j];
      const float d2 = (q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y) + (q.z - p.z) * (q.z - p.z);
      if (static_cast<int>(heap.size()) < k) {
        heap.push_back(d2);
        std::push_heap(heap.begin(), heap.end());
      } else if (d2 < heap.front()) {
        std::pop_heap(heap.begin(), heap.end());
        heap.back() = d2;
        std::push_heap(heap.begin(), heap.end());
      }
    };
    for (std::int64_t r = 0; r <= max_r; ++r) {
      if (r > kMaxRing) {  // an isolated point: every point, exactly
        heap.clear();
        for (std::size_t j = 0; j < n; ++j) offer(static_cast<int>(j));
        break;
      }
      for (std::int64_t dz = -r; dz <= r; ++dz)
        for (std::int64_t dy = -r; dy <= r; ++dy)
          for (std::int64_t dx = -r; dx <= r; ++dx) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // this ring only
            auto it = grid.find(cellKey(c[0] + dx, c[1] + dy, c[2] + dz));
            if (it == grid.end()) continue;
            for (int j : it->second) offer(j);
          }
      // Unvisited points lie farther than r cells from p.
      const float reach = r * cell;
      if (static_cast<int>(heap.size()) == k && heap.front() <= reach * reach) break;
    }
    double sum = 0;
    for (float d2 : heap) sum += std::sqrt(static_cast<double>(d2));
    score[i] = heap.empty() ? 0.0 : sum / heap.size();
  }
  double sum = 0, sq = 0;
  for (double v : score) sum += v, sq += v * v;
  const double mean = sum / n;
  const double var = n > 1 ? std::max(0.0, (sq - sum * sum / n) / (n - 1)) : 0.0;
  const double thr = mean + std_mul * std::sqrt(var);
  Cloud::Ptr out(new Cloud);
  out->reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (score[i] <= thr) out->push_back(in->points[i]);
  return out;
}

}  // namespace

int ObjectModel::integrate(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels,
                           const SE3& T_world_camera, const SE3& T_world_object, const StereoRig& rig) {
  if (depth.empty() || depth.type() != CV_32F || labels.size() != depth.size()) return 0;
  if (!bgr.empty() && bgr.size() != depth.size()) return 0;
  const cv::Mat lab = dense_detail::labels32(labels, depth.size());
  const cv::Mat mask = dense_detail::fusionMask(lab, id_, depth, rig, params_.object_label_border,
                                                params_.object_max_depth, params_.depth_edge_disparity);
  const SE3 T_oc = T_world_object.inverse() * T_world_camera;
  const Eigen::Matrix3f R = T_oc.linear().cast<float>();
  const Eigen::Vector3f t = T_oc.translation().cast<float>();
  const float ifx = 1.f / rig.fx, ify = 1.f / rig.fy, cx = rig.cx, cy = rig.cy;
  Cloud::Ptr fresh(new Cloud);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      if (!m[x]) continue;
      const Eigen::Vector3f p = R * Eigen::Vector3f((x - cx) * z[x] * ifx, (y - cy) * z[x] * ify, z[x]) + t;
      pcl::PointXYZRGB q;
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      if (bgr.empty()) {
        q.r = q.g = q.b = 128;
      } else if (bgr.channels() == 3) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        q.b = c[0], q.g = c[1], q.r = c[2];
      } else {
        q.r = q.g = q.b = bgr.at<std::uint8_t>(y, x);
      }
      fresh->push_back(q);
    }
  }
  ++keyframes_;
  if (fresh->empty()) return 0;
  const float leaf = static_cast<float>(params_.object_voxel_size);
  Cloud::Ptr batch = voxelFilter(fresh, leaf);
  if (params_.object_outlier_k > 0 && static_cast<int>(batch->size()) > params_.object_outlier_k) {
    batch = statisticalOutlierRemoval(batch, params_.object_outlier_k, params_.object_outlier_std, 4 * leaf);
  }
  const int added = static_cast<int>(batch->size());
  // Merge with the model and re-filter (the model's points weigh as much as the new ones).
  Cloud::Ptr all(new Cloud);
  all->reserve(cloud_.size() + batch->size());
  for (std::size_t i = 0; i < cloud_.size(); ++i) {
    pcl::PointXYZRGB q;
    q.x = cloud_.xyz[i].x();
    q.y = cloud_.xyz[i].y();
    q.z = cloud_.xyz[i].z();
    q.r = cloud_.rgb[i][0];
    q.g = cloud_.rgb[i][1];
    q.b = cloud_.rgb[i][2];
    all->push_back(q);
  }
  *all += *batch;
  Cloud::Ptr merged = voxelFilter(all, leaf);
  cloud_.xyz.clear();
  cloud_.rgb.clear();
  cloud_.xyz.reserve(merged->size());
  cloud_.rgb.reserve(merged->size());
  for (const auto& q : merged->points) {
    cloud_.xyz.emplace_back(q.x, q.y, q.z);
    cloud_.rgb.push_back({q.r, q.g, q.b});
  }
  return added;
}

}  // namespace dymslam
