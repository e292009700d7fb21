// Rigid motion of 3D-3D correspondences (p_prev -> p_cur) as a model family, with
// the residual measured as stereo reprojection error in the current images.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/segmentation/multi_model.h"

namespace dymslam {

// (u_left, v, u_right) of a camera-frame point; false if it is not in front of the camera.
bool projectStereoUvr(const StereoRig& rig, const Eigen::Vector3d& p_cam, Eigen::Vector3d* uvr);

// Least-squares rigid transform with dst_i ~ T * src_i (no scale); false if degenerate
// (fewer than 3 points or nearly collinear).
bool alignPointSets(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, SE3* T);

// Gauss-Newton with a Huber kernel on the stereo reprojection error of T * src_i
// against obs_i = (u_l, v, u_r). With disparity_weight k > 0 the residual is
// (u_l, v, k * disparity) instead: a disparity measured to sub-pixel precision at the
// keypoint counts k times a keypoint position (which moves by about a pixel from frame to
// frame as the corner is detected again). Returns the RMS error (pixels) of the points
// within `huber_px` * 3 after the last iteration (infinity if none; in the plain
// (u_l, v, u_r) error either way).
double refineStereoMotion(const StereoRig& rig, const std::vector<Eigen::Vector3d>& src,
                          const std::vector<Eigen::Vector3d>& obs, double huber_px, int iterations, SE3* T,
                          double disparity_weight = 0);

// Stereo reprojection residual (pixels, norm of the 3-vector) of T * p against uvr;
// a large value (1e4) for points behind the camera.
double stereoReprojectionError(const StereoRig& rig, const SE3& T, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& uvr);

// Refines T (camera <- object) on object points src observed at obs (u_l, v, u_r) (Huber,
// 8 iterations); returns the indices of those that fit it within fit_px.
std::vector<std::size_t> refineAndFit(const StereoRig& rig, const std::vector<Eigen::Vector3d>& src,
                                      const std::vector<Eigen::Vector3d>& obs, double huber_px, double fit_px,
                                      double disparity_weight, SE3* T);

ModelParams motionToParams(const SE3& T);   // 12 numbers: R column-major, t
SE3 paramsToMotion(const ModelParams& m);

// Data: p_prev (previous camera frame), p_cur (current camera frame, from stereo),
// obs = measured (u_l, v, u_r) in the current images. Model: T_cur_prev.
// Minimal sample: 3 (Umeyama/Horn), degenerate when the triangle is nearly a line in
// either frame or its side lengths change beyond the stereo depth uncertainty.
// Fit (minimal and refit): Umeyama, then Huber Gauss-Newton on the reprojection error.
class RigidMotionFamily : public ModelFamily {
 public:
  RigidMotionFamily(const StereoRig& rig, std::vector<Eigen::Vector3d> p_prev, std::vector<Eigen::Vector3d> p_cur,
                    std::vector<Eigen::Vector3d> obs);
  int size() const override { return static_cast<int>(p_prev_.size()); }
  int minimalSampleSize() const override { return 3; }
  bool isDegenerate(const std::vector<int>& s) const override;
  bool fit(const std::vector<int>& points, ModelParams* model) const override;
  void residuals(const ModelParams& model, const std::vector<int>& points, double* out) const override;
  Eigen::VectorXd location(int i) const override { return p_cur_[i]; }

  double huber_px = 2.0;           // refit kernel
  int refine_iterations = 5;
  double min_triangle_area = 1e-4; // m^2
  double rigidity_tolerance = 0.05; // side length change tolerated: this + 3 sigma_z (metres)

 private:
  StereoRig rig_;
  std::vector<Eigen::Vector3d> p_prev_, p_cur_, obs_;
};

}  // namespace dymslam
