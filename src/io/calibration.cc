#include "dymslam/io/calibration.h"

#include <cmath>
#include <sstream>

namespace dymslam {
namespace {

std::string num(double v) {
  std::ostringstream ss;
  ss.precision(10);
  ss << v;
  return ss.str();
}

Status bad(const std::string& msg) { return Status(Error{"invalid calibration: " + msg}); }

}  // namespace

bool CameraIntrinsics::hasDistortion() const {
  for (double d : dist)
    if (d != 0.0) return true;
  return false;
}

Status CameraIntrinsics::check(const std::string& who, bool require_size) const {
  if (require_size && (width <= 0 || height <= 0))
    return bad(who + ": image size must be positive (got " + std::to_string(width) + "x" +
               std::to_string(height) + ")");
  if (width < 0 || height < 0) return bad(who + ": negative image size");
  if (!std::isfinite(fx) || !std::isfinite(fy) || !(fx > 0) || !(fy > 0))
    return bad(who + ": focal lengths must be positive and finite (fx=" + num(fx) + ", fy=" + num(fy) + ")");
  if (!std::isfinite(cx) || !std::isfinite(cy))
    return bad(who + ": principal point must be finite (cx=" + num(cx) + ", cy=" + num(cy) + ")");
  if (width > 0 && height > 0 && (cx < 0 || cx > width || cy < 0 || cy > height))
    return bad(who + ": principal point (" + num(cx) + ", " + num(cy) + ") lies outside the " + std::to_string(width) +
               "x" + std::to_string(height) + " image");
  if (fx / fy > 2.0 || fy / fx > 2.0)
    return bad(who + ": aspect ratio fx/fy=" + num(fx / fy) + " is implausible");
  if (!(dist.empty() || dist.size() == 4 || dist.size() == 5 || dist.size() == 8))
    return bad(who + ": distortion must have 0, 4, 5 or 8 coefficients (got " +
               std::to_string(dist.size()) + ")");
  for (size_t i = 0; i < dist.size(); ++i)
    if (!std::isfinite(dist[i])) return bad(who + ": distortion coefficient " + std::to_string(i) + " is not finite");
  return Status::Ok();
}

Status StereoCalibration::check(bool require_size) const {
  if (Status s = left.check("left camera", require_size); !s) return s;
  if (Status s = right.check("right camera", require_size); !s) return s;
  if (left.width != right.width || left.height != right.height)
    return bad("left and right image sizes differ (" + std::to_string(left.width) + "x" +
               std::to_string(left.height) + " vs " + std::to_string(right.width) + "x" +
               std::to_string(right.height) + ")");
  const Eigen::Matrix3d R = T_left_right.linear();
  const Eigen::Vector3d t = T_left_right.translation();
  if (!R.allFinite() || !t.allFinite()) return bad("T_left_right has non-finite entries");
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-3) return bad("T_left_right rotation is not orthonormal (|R^T R - I| = " + num(ortho) + ")");
  if (R.determinant() < 0) return bad("T_left_right rotation is a reflection (det < 0)");
  const double b = t.norm();
  if (!(b > 1e-6)) return bad("baseline is zero (T_left_right translation " + num(t.x()) + " " + num(t.y()) + " " + num(t.z()) + ")");
  if (b > 10) return bad("baseline " + num(b) + " m is implausible (expected metres)");
  if (t.x() <= 0 || std::abs(t.x()) < std::abs(t.y()) || std::abs(t.x()) < std::abs(t.z()))
    return bad("the right camera must lie at +x of the left camera (T_left_right translation " + num(t.x()) +
               " " + num(t.y()) + " " + num(t.z()) + "); are left and right swapped, or is the transform inverted?");
  const double angle = rotationAngle(R);
  if (angle > 30.0 * M_PI / 180.0)
    return bad("rotation between the cameras is " + num(angle * 180 / M_PI) + " deg; not a stereo pair");
  if (rectified) {
    const double tol = 1e-6 * std::max(1.0, left.fx);
    if (left.hasDistortion() || right.hasDistortion()) return bad("marked rectified but has distortion coefficients");
    if (std::abs(left.fx - right.fx) > tol || std::abs(left.fy - right.fy) > tol ||
        std::abs(left.cx - right.cx) > tol || std::abs(left.cy - right.cy) > tol)
      return bad("marked rectified but left and right intrinsics differ");
    if (angle > 1e-6 || std::abs(t.y()) > 1e-6 * b || std::abs(t.z()) > 1e-6 * b)
      return bad("marked rectified but the cameras are rotated or displaced off the x axis");
  }
  return Status::Ok();
}

void fillImageSize(StereoCalibration& calib, int width, int height) {
  for (CameraIntrinsics* c : {&calib.left, &calib.right}) {
    if (c->width <= 0 || c->height <= 0) {
      c->width = width;
      c->height = height;
    }
  }
}

}  // namespace dymslam
