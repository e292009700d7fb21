// An object's dense surface model and the alignment of a frame's dense points to it.
//
// The model is the object's dense stereo points (those direct alignment used: its pixels with
// local disparity, background pixels dropped) fused in the object's own frame on a voxel grid:
// per voxel the mean point and mean normal. A frame's points are aligned to it by point-to-plane
// ICP (Gauss-Newton, Huber-weighted, correspondences from the voxel and its 26 neighbours), each
// residual weighted by the point's stereo depth noise. Aligning to the model, not to the frame
// before, measures the object's pose against everything seen of it: rotation error does not
// build up frame by frame, and a small turn is measured against a surface fused from many views.
// The result carries its information matrix (from the Jacobians and the noise), so the object's
// window optimisation can weigh it against the feature residuals. Thread-free; deterministic.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam {

// A dense point of a frame (camera frame) and a unit direction on the side it is seen from:
// its surface normal where known, else the direction towards the camera.
struct SurfaceSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
};

// The voxel should be no finer than the samples' depth noise: finer, a noisy surface fills a
// thick shell of voxels whose means are not on it (the alignment's covariance then understates
// its error).
class ObjectSurface {
 public:
  explicit ObjectSurface(double voxel_m = 0.02);

  // The samples (camera frame) join the model at the object's pose T_object_camera.
  void fuse(const std::vector<SurfaceSample>& samples, const SE3& T_object_camera);
  // The model point (voxel mean) nearest to p (object frame) among the voxel of p and its 26
  // neighbours whose normal is within acos(min_cos) of `normal`, with its normal (and, if
  // count is not null, how many samples it averages); false when there is none.
  bool nearest(const Eigen::Vector3d& p, const Eigen::Vector3d& normal, double min_cos, Eigen::Vector3d* q,
               Eigen::Vector3d* n, int* count = nullptr) const;
  std::size_t size() const { return voxels_.size(); }
  double voxel() const { return voxel_; }
  std::vector<SurfaceSample> points() const;  // the model (object frame), voxel by voxel
  // The model in another object frame: every point p becomes X * p (X: new <- old).
  void transform(const SE3& X);
  // The model's depth in a camera at T_camera_object (CV_32F, rig.width x rig.height, 0: none):
  // each voxel seen at least min_count times is a small disc on its fitted plane (radius: half
  // a voxel), nearest surface first.
  cv::Mat renderDepth(const SE3& T_camera_object, const StereoRig& rig, int min_count = 2) const;
  // Another model of the same object (same frame) joins this one, voxel by voxel.
  void merge(const ObjectSurface& other);
  void clear() { voxels_.clear(); }

 private:
  struct Voxel {
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_n = Eigen::Vector3d::Zero();
    int count = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // fitted to the neighbours (zero: too few)
  };
  // Each voxel's normal: the plane through its and its neighbours' means (at least 4 of them;
  // a single frame's depth is too noisy at the voxel's scale for a normal of its own), facing
  // the way its samples' normals do.
  void updateNormals();
  std::int64_t key(const Eigen::Vector3i& c) const;
  Eigen::Vector3i cell(const Eigen::Vector3d& p) const;

  double voxel_;
  std::unordered_map<std::int64_t, Voxel> voxels_;
};

struct SurfaceAlignOptions {
  int max_iterations = 10;
  double sigma_disparity_px = 0.3;  // the samples' disparity noise (their depth noise follows)
  double gate_sigmas = 3.0;         // a correspondence: within this many depth sigmas (or 1.5 voxels)
  // a correspondence: the model's normal and the sample's direction agree this well (0: the
  // model's surface faces the sample's side; higher where samples carry normals of their own)
  double min_normal_cos = 0.0;
  double huber_sigmas = 2.0;        // Huber kernel of the normalised point-to-plane residual
  double correlation = 1.0;         // the samples' noise is shared by about this many (smoothing): information / this
  int min_inliers = 100;            // correspondences needed
  double min_inlier_share = 0.3;    // of the samples
};

struct SurfaceAlignResult {
  bool ok = false;
  SE3 T_object_camera = SE3::Identity();
  // Of a left perturbation exp([w, v]) * T_object_camera (rotation w first, then translation v,
  // object frame): the inverse covariance of the estimate.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  int inliers = 0;
  int iterations = 0;
  double rms_sigmas = 0;  // RMS normalised residual of the inliers at the end
};

// Aligns the samples (camera frame) to the model, starting at T_init (object <- camera). A
// residual's variance is the sample's depth noise plus the model point's (the same noise over
// the samples its voxel averages).
SurfaceAlignResult alignToSurface(const ObjectSurface& model, const std::vector<SurfaceSample>& samples,
                                  const SE3& T_init, const StereoRig& rig, const SurfaceAlignOptions& opt = {});

}  // namespace dymslam
