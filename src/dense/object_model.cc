#include "dymslam/dense/object_model.h"

#include <pcl/filters/statistical_outlier_removal.h>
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
    Cloud::Ptr clean(new Cloud);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZRGB> sor;
    sor.setInputCloud(batch);
    sor.setMeanK(params_.object_outlier_k);
    sor.setStddevMulThresh(params_.object_outlier_std);
    sor.filter(*clean);
    batch = clean;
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
