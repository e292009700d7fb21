#include "dymslam/io/orbslam_settings.h"

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/param_reader.h"
#include "dymslam/core/text_excerpt.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "text_util.h"

namespace dymslam {
namespace {

class Reader {
 public:
  Reader(const cv::FileNode& root) : root_(root) {}

  bool has(const std::string& key) const { return !root_[key].empty() && !root_[key].isNone(); }

  std::optional<double> num(const std::string& key, bool required) {
    const cv::FileNode n = root_[key];
    if (n.empty() || n.isNone()) {
      if (required) errors.push_back(key + ": missing");
      return std::nullopt;
    }
    if (!n.isReal() && !n.isInt()) {
      errors.push_back(key + ": not a number");
      return std::nullopt;
    }
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) {
      errors.push_back(key + ": not finite");
      return std::nullopt;
    }
    return v;
  }

  std::optional<int> integer(const std::string& key, bool required) {
    auto v = num(key, required);
    if (!v) return std::nullopt;
    if (*v != std::floor(*v) || *v <= 0 || *v > 100000) {
      errors.push_back(key + ": must be a positive integer");
      return std::nullopt;
    }
    return static_cast<int>(*v);
  }

  cv::Mat mat(const std::string& key, int rows, int cols, bool required) {
    const cv::FileNode n = root_[key];
    if (n.empty() || n.isNone()) {
      if (required) errors.push_back(key + ": missing");
      return cv::Mat();
    }
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
    if (m.empty()) {
      errors.push_back(key + ": not an opencv-matrix");
      return cv::Mat();
    }
    m.convertTo(m, CV_64F);
    if (rows > 0 && cols > 0 && (m.rows != rows || m.cols != cols)) {
      errors.push_back(key + ": expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                       std::to_string(m.rows) + "x" + std::to_string(m.cols));
      return cv::Mat();
    }
    if (!cv::checkRange(m)) {
      errors.push_back(key + ": has non-finite entries");
      return cv::Mat();
    }
    return m;
  }

  // fx fy cx cy and distortion with the given prefix ("Camera.", "Camera1.").
  CameraIntrinsics camera(const std::string& p) {
    CameraIntrinsics c;
    c.fx = num(p + "fx", true).value_or(0);
    c.fy = num(p + "fy", true).value_or(0);
    c.cx = num(p + "cx", true).value_or(0);
    c.cy = num(p + "cy", true).value_or(0);
    const bool any = has(p + "k1") || has(p + "k2") || has(p + "p1") || has(p + "p2");
    if (any) {
      for (const char* k : {"k1", "k2", "p1", "p2"}) c.dist.push_back(num(p + k, true).value_or(0));
      if (has(p + "k3")) c.dist.push_back(num(p + "k3", true).value_or(0));
    }
    if (!c.hasDistortion()) c.dist.clear();
    return c;
  }

  std::vector<std::string> errors;

 private:
  cv::FileNode root_;
};

SE3 toSE3(const cv::Mat& T) {
  SE3 out = SE3::Identity();
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = T.at<double>(i, j);
    out.translation()(i) = T.at<double>(i, 3);
  }
  out.linear() = R;
  return out;
}

double orthoError(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

// ORB-SLAM2 LEFT.K/D/R/P style.
void readExplicitRectification(Reader& rd, StereoCalibration& c) {
  CameraIntrinsics* cams[2] = {&c.left, &c.right};
  cv::Mat R[2], P[2];
  const char* side[2] = {"LEFT.", "RIGHT."};
  for (int i = 0; i < 2; ++i) {
    const std::string s = side[i];
    cv::Mat K = rd.mat(s + "K", 3, 3, true);
    cv::Mat D = rd.mat(s + "D", 0, 0, true);
    R[i] = rd.mat(s + "R", 3, 3, true);
    P[i] = rd.mat(s + "P", 3, 4, true);
    cams[i]->width = rd.integer(s + "width", false).value_or(0);
    cams[i]->height = rd.integer(s + "height", false).value_or(0);
    if (!K.empty()) {
      cams[i]->fx = K.at<double>(0, 0);
      cams[i]->fy = K.at<double>(1, 1);
      cams[i]->cx = K.at<double>(0, 2);
      cams[i]->cy = K.at<double>(1, 2);
    }
    if (!D.empty()) {
      cv::Mat d = D.reshape(1, 1);
      for (int j = 0; j < d.cols; ++j) cams[i]->dist.push_back(d.at<double>(0, j));
    }
  }
  if (R[0].empty() || R[1].empty() || P[1].empty()) return;
  const double f = P[1].at<double>(0, 0);
  const double b = f > 0 ? -P[1].at<double>(0, 3) / f : 0.0;
  if (!(b > 0)) {
    rd.errors.push_back("RIGHT.P: P[0][3] must be -fx*baseline < 0");
    return;
  }
  // Rectified frames: X_rl = R1 X_l, X_rr = R2 X_r = X_rl - (b,0,0).
  Eigen::Matrix3d R1, R2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R1(i, j) = R[0].at<double>(i, j);
      R2(i, j) = R[1].at<double>(i, j);
    }
  if (orthoError(R1) > 1e-3 || orthoError(R2) > 1e-3) {
    rd.errors.push_back("LEFT.R/RIGHT.R: not rotation matrices");
    return;
  }
  R1 = nearestRotation(R1);
  R2 = nearestRotation(R2);
  c.T_left_right.linear() = R1.transpose() * R2;
  c.T_left_right.translation() = R1.transpose() * Eigen::Vector3d(b, 0, 0);
  c.rectified = false;
}

}  // namespace

Result<StereoCalibration> readOrbSlamSettings(const cv::FileNode& root, const std::string& source) {
  if (!root.isMap() || root.size() == 0)
    return Error{source + ": no camera settings (the file's top level is not a map of 'Key: value' lines)"};
  Reader rd(root);
  StereoCalibration c;
  if (rd.has("Camera.type")) {
    const cv::FileNode n = root["Camera.type"];
    const std::string type = n.isString() ? static_cast<std::string>(n) : std::string();
    if (type != "PinHole")
      return Error{source + ": Camera.type '" + textExcerpt(type) + "' is not supported (only PinHole)"};
  }
  if (rd.has("LEFT.K") && !rd.has("Camera.fx") && !rd.has("Camera1.fx")) {
    readExplicitRectification(rd, c);
  } else {
    const bool v3 = rd.has("Camera1.fx");
    c.left = rd.camera(v3 ? "Camera1." : "Camera.");
    const auto w = rd.integer("Camera.width", false);
    const auto h = rd.integer("Camera.height", false);
    if (w.has_value() != h.has_value()) rd.errors.push_back("Camera.width/Camera.height: give both or neither");
    c.left.width = w.value_or(0);
    c.left.height = h.value_or(0);
    if (rd.has("Stereo.T_c1_c2")) {
      cv::Mat T = rd.mat("Stereo.T_c1_c2", 4, 4, true);
      if (!rd.has("Camera2.fx")) rd.errors.push_back("Camera2.fx: missing (needed with Stereo.T_c1_c2)");
      c.right = rd.camera("Camera2.");
      c.right.width = c.left.width;
      c.right.height = c.left.height;
      if (!T.empty()) {
        c.T_left_right = toSE3(T);
        const double e = orthoError(c.T_left_right.linear());
        if (e > 1e-3)
          rd.errors.push_back("Stereo.T_c1_c2: rotation is not orthonormal (|R^T R - I| = " + std::to_string(e) + ")");
        else
          c.T_left_right.linear() = nearestRotation(c.T_left_right.linear());
        const cv::Mat last = T.row(3);
        if (std::abs(last.at<double>(0, 3) - 1) > 1e-9 || cv::norm(last.colRange(0, 3)) > 1e-9)
          rd.errors.push_back("Stereo.T_c1_c2: last row must be 0 0 0 1");
      }
      c.rectified = false;
    } else {
      std::optional<double> b;
      if (rd.has("Stereo.b")) b = rd.num("Stereo.b", true);
      else if (rd.has("Camera.b")) b = rd.num("Camera.b", true);
      else if (rd.has("Camera.bf")) {
        auto bf = rd.num("Camera.bf", true);
        if (bf && c.left.fx > 0) b = *bf / c.left.fx;
      } else {
        rd.errors.push_back("baseline: none of Camera.bf, Camera.b, Stereo.b or Stereo.T_c1_c2 given");
      }
      if (b && !(*b > 0)) rd.errors.push_back("baseline must be positive (got " + std::to_string(*b) + ")");
      c.right = c.left;
      c.T_left_right.translation() = Eigen::Vector3d(b.value_or(0), 0, 0);
      c.rectified = !c.left.hasDistortion();  // distorted but parallel: undistort only
    }
  }
  if (!rd.errors.empty()) {
    std::ostringstream ss;
    ss << source << ": bad camera settings:";
    for (const auto& e : rd.errors) ss << "\n  " << e;
    return Error{ss.str()};
  }
  if (Status s = c.check(false); !s) return Error{source + ": " + s.message()};
  return c;
}

Result<StereoCalibration> loadOrbSlamSettings(const std::string& path) {
  if (const std::string why = notAFileReason(path); !why.empty()) return Error{path + ": settings file " + why};
  if (Status s = checkSettingsFile(path); !s) return Error{path + ": " + s.message()};
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
      return Error{path + ": cannot open settings file"};
  } catch (const cv::Exception& e) {
    return Error{path + ": not a valid OpenCV YAML file (" + e.err + ")"};
  }
  return readOrbSlamSettings(fs.root(), path);
}

}  // namespace dymslam
