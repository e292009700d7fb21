// Velocity of a moving object from its recent poses, and its position predicted ahead:
// objects/<id>/velocity.txt and prediction.txt (see README "Outputs"). Pure and causal: the
// velocity at t uses only the poses at or before t, those of the last window_s seconds
// (System.velocity_window_s, 0.5 s: 8 poses at 15 Hz, 6 at 10 Hz).
//
// Fit over the n >= 3 poses (t_i, R_i, p_i) of the window, tau_i = t_i - t (<= 0):
//   1. angular velocity w (world frame): phi_i = log(R_i R_n^T) (the rotation from now to pose
//      i; exactly tau_i w at constant w) fitted by least squares as b + tau_i w (the intercept
//      takes the error of the latest rotation); sigma_w = the slope's standard error
//      s_w / sqrt(sum (tau_i - mean tau)^2), s_w^2 = sum |residual_i|^2 / (3 (n - 2)).
//   2. the origin's path, given w, by linear least squares in 6 unknowns, with two models:
//      - constant twist (screw): T(t + s) = exp(s xi) T(t), xi = (rho, w) (core/lie.h), so
//        p_i = Exp(tau_i w) a + tau_i V(tau_i w) rho: the object turns about an axis fixed in
//        the world (a vehicle on a curve, a turntable) and the origin, off the axis, moves on
//        an arc; v = w x a + rho;
//      - straight line: p_i = a + tau_i v: an object carried along a line whatever it spins
//        about (the origin moves on a line when it is the spin centre; w is still reported);
//      the one with the smaller residual sum (same number of unknowns) is taken (both fit an
//      object that neither turns nor accelerates). a = the fitted origin now.
//      Residual variance s^2 = RSS / (3n - 6), covariance of the unknowns s^2 (A^T A)^-1;
//      sigma_v = sqrt(trace(cov v) / 3), for the twist plus sigma_w^2 (dv/dw)(dv/dw)^T (the
//      error of w bends the arc; dv/dw by a numerical difference of the fit).
//   prediction at t + dt: the fitted model run on, Exp(dt w) a + dt V(dt w) rho or a + dt v.
// sigma_v and sigma_w are 1-sigma errors per component from the residuals (the error norm is
// about sqrt(3) sigma): they account for white pose noise, not for errors that are smooth over
// the window (drift of the object's pose, acceleration), which dominate on the dev sequences.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/lie.h"
#include "dymslam/core/pose.h"
#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

enum class VelocityModel {
  kAuto,           // the constant twist or the straight line, the one with the smaller residuals
  kConstantTwist,  // only the constant twist
  kLinear,         // only the straight line
};

struct ObjectVelocityParams {
  double window_s = 0.5;  // poses with t_i >= t - window_s are fitted
  VelocityModel model = VelocityModel::kAuto;
};

// Poses needed in the window for a velocity (and a residual for its sigma).
constexpr int kMinVelocityPoses = 3;
// The prediction horizons written to prediction.txt (s).
constexpr double kPredictionHorizons[] = {0.5, 1.0};

struct ObjectVelocity {
  bool valid = false;     // false: fewer than kMinVelocityPoses poses in the window
  int poses = 0;          // poses in the window
  Eigen::Vector3d v = Eigen::Vector3d::Constant(NAN);  // velocity of the object frame's origin (m/s), world
  Eigen::Vector3d w = Eigen::Vector3d::Constant(NAN);  // angular velocity (rad/s), world
  double sigma_v = NAN, sigma_w = NAN;                 // 1-sigma per component (m/s, rad/s)
  Eigen::Vector3d position = Eigen::Vector3d::Constant(NAN);  // fitted origin at t (a)
  VelocityModel model = VelocityModel::kLinear;                // the model fitted (twist or linear)
  Eigen::Matrix<double, 6, 1> coef = Eigen::Matrix<double, 6, 1>::Constant(NAN);  // (a, rho) or (a, v)

  // The origin's position dt seconds after t (NaN when not valid).
  Eigen::Vector3d predict(double dt) const;
};

// Velocity at poses.back().t from `poses` (time-ordered, strictly increasing t; only those
// within params.window_s of the last are used).
ObjectVelocity fitObjectVelocity(const std::vector<StampedPose>& poses, const ObjectVelocityParams& params);

// One object's poses as they come (in time order), the velocity at each.
class ObjectVelocityTracker {
 public:
  explicit ObjectVelocityTracker(ObjectVelocityParams params = {}) : params_(params) {}
  // Adds the pose at t and returns the velocity at t from the poses known up to it. A pose at
  // or before the last one added (never in time order as written) replaces the poses from
  // its time on.
  ObjectVelocity add(double t, const SE3& T_world_object);

 private:
  ObjectVelocityParams params_;
  std::vector<StampedPose> window_;
};

// "t vx vy vz wx wy wz sigma_v sigma_w" ("nan" for the values when not valid).
std::string formatVelocityLine(double t, const ObjectVelocity& v);
// "t t_ahead x y z" per kPredictionHorizons, '\n'-separated.
std::string formatPredictionLines(double t, const ObjectVelocity& v);

}  // namespace dymslam
