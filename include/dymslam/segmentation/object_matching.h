// Matching a tracked object's stored points (object frame, with ORB descriptors) to the
// features of a frame: by projection with a predicted pose (frame-to-frame tracking of
// an object whose feature tracks were lost), and by descriptors alone with a 3D-3D RANSAC
// (recognising an object that comes back into view). Thread-free.
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

struct ObjectPoint {
  Eigen::Vector3d p_obj = Eigen::Vector3d::Zero();  // object frame
  int n = 0;                                         // observations fused (capped)
  std::uint64_t last_seen = 0;
  std::array<std::uint8_t, 32> desc{};
  bool has_desc = false;
};

using ObjectPoints = std::unordered_map<long, ObjectPoint>;  // key: the feature track id

struct ObjectPointMatch {
  int feature = -1;  // index into the frame's features
  long key = -1;     // the stored point
};

int hamming256(const std::uint8_t* a, const std::uint8_t* b);

// Mean camera-frame point of the given features that have depth (zero if none).
Eigen::Vector3d featureCentroid(const TrackedFrame& frame, const std::vector<int>& features);

// Per-axis 2nd to 98th percentile of the points fused from at least 3 observations (object
// frame); false (nothing written) when there are fewer than 10 of them.
bool pointExtent(const ObjectPoints& points, Eigen::Vector3d* lo, Eigen::Vector3d* hi);

// Stored points seen within `max_age` frames, projected with T_camera_object, each
// matched to the best unclaimed stereo feature within `radius_px` (Hamming <= max_hamming,
// best < ratio * second best, depth within 0.1 m + 10 % of the prediction); one feature per
// point. The caller passes only the points still to be found (not those matched by track id).
std::vector<ObjectPointMatch> matchByProjection(const ObjectPoints& points, const SE3& T_camera_object,
                                                const TrackedFrame& frame, const StereoRig& rig,
                                                const std::vector<char>& claimed, double radius_px, int max_hamming,
                                                double ratio, std::uint64_t max_age);

// Descriptor matches of the given features (stereo ones) to all stored points, then a
// 3D-3D RANSAC (3-point alignment, inliers by stereo reprojection <= inlier_px) and a
// refinement. Returns false when fewer than min_inliers fit. Deterministic for a seed.
bool relocaliseObject(const ObjectPoints& points, const TrackedFrame& frame, const std::vector<int>& features,
                      const StereoRig& rig, int max_hamming, double ratio, double inlier_px, int min_inliers,
                      std::uint32_t seed, SE3* T_camera_object, std::vector<ObjectPointMatch>* inliers);

// Share of the given features (with descriptors) whose best descriptor match among the
// stored points passes max_hamming and the ratio test; -1 when nothing can be compared (no
// descriptors in the frame or among the points, no features).
double descriptorShare(const ObjectPoints& points, const TrackedFrame& frame, const std::vector<int>& features,
                       int max_hamming, double ratio);

// Whether a cluster's world velocity (per frame, from its centroid over `frames` frames; its
// n features at mean depth z) agrees with an object's: |difference| <= rel * the larger speed
// + abs_m, and along the viewing ray (world unit vector `ray`) also up to three standard
// deviations of the centroid's stereo depth noise (sigma_d_px of disparity per feature):
// one-frame velocities of distant clusters are noisy mostly in depth.
bool clusterVelocityAgrees(const Eigen::Vector3d& v_cluster, const Eigen::Vector3d& v_object,
                           const Eigen::Vector3d& ray, double z, std::size_t n, int frames, const StereoRig& rig,
                           double rel, double abs_m, double sigma_d_px = 0.3);
// The same test as a ratio: the larger of the two differences over its tolerance (agrees: <= 1).
double clusterVelocityRatio(const Eigen::Vector3d& v_cluster, const Eigen::Vector3d& v_object, const Eigen::Vector3d& ray,
                            double z, std::size_t n, int frames, const StereoRig& rig, double rel, double abs_m,
                            double sigma_d_px = 0.3);

// Translation (camera frame) that best lays the given camera-frame points onto the stored
// points placed with T_camera_object: a grid search over +-search_m in step_m steps of the
// number of points landing in an occupied voxel (size step_m) of the model, then the mean
// offset of those points to their voxels' centres. Returns the number of points that land
// (0: none; *shift untouched).
int alignToModel(const ObjectPoints& points, const SE3& T_camera_object, const std::vector<Eigen::Vector3d>& pts_cam,
                 double search_m, double step_m, Eigen::Vector3d* shift);

}  // namespace dymslam
