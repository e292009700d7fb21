#include "dymslam/segmentation/geometric_models.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace dymslam {

bool LineFamily2D::isDegenerate(const std::vector<int>& s) const {
  return s.size() < 2 || (pts_[s[0]] - pts_[s[1]]).norm() < 1e-9;
}

bool LineFamily2D::fit(const std::vector<int>& points, ModelParams* model) const {
  if (points.size() < 2) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : points) mean += pts_[i];
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (int i : points) C += (pts_[i] - mean) * (pts_[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  if (es.eigenvalues()(1) < 1e-18) return false;  // all points coincide
  const Eigen::Vector2d n = es.eigenvectors().col(0);  // smallest eigenvalue: normal
  model->resize(3);
  *model << n.x(), n.y(), -n.dot(mean);
  return true;
}

void LineFamily2D::residuals(const ModelParams& m, const std::vector<int>& points, double* out) const {
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d& p = pts_[points[k]];
    out[k] = std::abs(m(0) * p.x() + m(1) * p.y() + m(2));
  }
}

bool PlaneFamily3D::isDegenerate(const std::vector<int>& s) const {
  if (s.size() < 3) return true;
  const Eigen::Vector3d a = pts_[s[1]] - pts_[s[0]], b = pts_[s[2]] - pts_[s[0]];
  return a.cross(b).norm() < 1e-9 * (1 + a.squaredNorm() + b.squaredNorm());
}

bool PlaneFamily3D::fit(const std::vector<int>& points, ModelParams* model) const {
  if (points.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : points) mean += pts_[i];
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : points) C += (pts_[i] - mean) * (pts_[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.eigenvalues()(1) < 1e-18) return false;  // collinear
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  model->resize(4);
  *model << n.x(), n.y(), n.z(), -n.dot(mean);
  return true;
}

void PlaneFamily3D::residuals(const ModelParams& m, const std::vector<int>& points, double* out) const {
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& p = pts_[points[k]];
    out[k] = std::abs(m(0) * p.x() + m(1) * p.y() + m(2) * p.z() + m(3));
  }
}

}  // namespace dymslam
