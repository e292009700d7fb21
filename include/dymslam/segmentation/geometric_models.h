// Simple model families for the multi-model engine: 2D lines and 3D planes
// (residual = point-to-line / point-to-plane distance). Used by the tests and the
// benchmark; also a reference for writing a ModelFamily.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "dymslam/segmentation/multi_model.h"

namespace dymslam {

// Line a x + b y + c = 0 with a^2 + b^2 = 1; params (a, b, c).
class LineFamily2D : public ModelFamily {
 public:
  explicit LineFamily2D(std::vector<Eigen::Vector2d> pts) : pts_(std::move(pts)) {}
  int size() const override { return static_cast<int>(pts_.size()); }
  int minimalSampleSize() const override { return 2; }
  bool isDegenerate(const std::vector<int>& s) const override;
  bool fit(const std::vector<int>& points, ModelParams* model) const override;
  void residuals(const ModelParams& model, const std::vector<int>& points, double* out) const override;
  Eigen::VectorXd location(int i) const override { return pts_[i]; }

 private:
  std::vector<Eigen::Vector2d> pts_;
};

// Plane n . p + d = 0 with |n| = 1; params (nx, ny, nz, d).
class PlaneFamily3D : public ModelFamily {
 public:
  explicit PlaneFamily3D(std::vector<Eigen::Vector3d> pts) : pts_(std::move(pts)) {}
  int size() const override { return static_cast<int>(pts_.size()); }
  int minimalSampleSize() const override { return 3; }
  bool isDegenerate(const std::vector<int>& s) const override;
  bool fit(const std::vector<int>& points, ModelParams* model) const override;
  void residuals(const ModelParams& model, const std::vector<int>& points, double* out) const override;
  Eigen::VectorXd location(int i) const override { return pts_[i]; }

 private:
  std::vector<Eigen::Vector3d> pts_;
};

}  // namespace dymslam
