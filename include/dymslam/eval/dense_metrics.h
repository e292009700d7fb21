// Dense 4D-reconstruction metrics against a dev-sequence ground truth
// (depth/%06d.png 16-bit mm planar, masks/%06d.png, poses.txt, calib.txt):
//  - static map: ghost share and consistent share (see map_metrics.h), the map
//    projected into every n-th GT frame, in the run's world = GT world (no alignment);
//  - object models: completeness / accuracy against GT surface samples of the object,
//    built in the GT object frame from GT depth + mask + camera and object poses.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/eval/map_metrics.h"
#include "dymslam/trajectory/ground_truth.h"

namespace dymslam {

// Fixed-radius neighbour test on a uniform voxel hash (cell = radius).
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3f>& points, double radius);
  // True when some stored point lies within the radius of p.
  bool hasNeighbour(const Eigen::Vector3f& p) const;
  std::size_t size() const { return points_.size(); }

 private:
  std::uint64_t key(int x, int y, int z) const;
  std::vector<Eigen::Vector3f> points_;
  double cell_;
  float r2_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

// One point per occupied voxel (the centroid of the points in it), order by first occurrence.
std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel);

struct CoverageStats {
  std::size_t gt_samples = 0, model_points = 0;
  std::size_t gt_covered = 0;  // GT samples with a model point within the radius
  std::size_t model_near = 0;  // model points with a GT sample within the radius
  double completeness() const { return gt_samples ? double(gt_covered) / gt_samples : 0; }
  double accuracy() const { return model_points ? double(model_near) / model_points : 0; }
};

// Both clouds in the same frame.
CoverageStats modelCoverage(const std::vector<Eigen::Vector3f>& gt_samples,
                            const std::vector<Eigen::Vector3f>& model, double radius);

// Pixels with mask == object_id and depth > 0 (depth CV_16U mm or CV_32F m; mask CV_8U),
// back-projected and moved into the object frame: inv(T_world_object) * T_world_camera * p_cam.
void appendObjectSurface(const cv::Mat& depth, const cv::Mat& mask, int object_id, const SE3& T_world_camera,
                         const SE3& T_world_object, const StereoRig& rig, std::vector<Eigen::Vector3f>* out);

// The rig of a dev sequence: calib.txt (KITTI P2/P3) and the size of depth/000000.png.
Result<StereoRig> loadGtDenseRig(const std::string& gt_dir);

// True when the GT directory has calib.txt, depth/ and masks/.
bool hasGtDense(const std::string& gt_dir);

// depth/%06d.png (CV_16U, millimetres) and masks/%06d.png (CV_8U) of one frame.
struct GtDenseFrame {
  bool found = false;  // false when either file is missing (not an error)
  cv::Mat depth, mask;
};

// Loads GT frames on demand and keeps them (a run's evaluation touches each frame for the
// static map and for every object).
class GtDenseFrames {
 public:
  GtDenseFrames(std::string gt_dir, const StereoRig& rig) : dir_(std::move(gt_dir)), rig_(rig) {}
  // An error names the file that is unreadable or has the wrong type or size.
  Result<const GtDenseFrame*> get(int frame);
  const StereoRig& rig() const { return rig_; }

 private:
  std::string dir_;
  StereoRig rig_;
  std::unordered_map<int, GtDenseFrame> frames_;
};

struct StaticMapEval {
  GhostStats stats;
  int frames = 0;  // GT frames with depth that were used
};

// staticMapGhostStats over GT frames 0, every, 2*every, ... (T_world_camera = gt_camera[f]);
// the points are in the GT world (no alignment).
Result<StaticMapEval> evaluateStaticMapAgainstGt(const std::vector<Eigen::Vector3f>& points_world,
                                                 const Trajectory& gt_camera, GtDenseFrames* frames,
                                                 int every, double tol_px);

// GT surface samples of object `id` in its GT object frame, from the observations whose frame
// is a multiple of `every`, voxel-downsampled.
Result<std::vector<Eigen::Vector3f>> gtObjectSamples(const std::vector<ObjectObservation>& obs, int id,
                                                     const Trajectory& gt_camera, GtDenseFrames* frames,
                                                     int every, double voxel);

}  // namespace dymslam
