#include "dymslam/core/pose.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dymslam {

TEST(PoseTest, RotationAngleOverWholeRange) {
  for (double a : {0.0, 1e-7, 0.3, 1.5, 3.0, M_PI}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotationAngle(R), a, 1e-9) << a;
  }
}

TEST(PoseTest, NearestRotationIsOrthonormal) {
  Eigen::Matrix3d M = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  M(0, 1) += 1e-4;
  const Eigen::Matrix3d R = nearestRotation(M);
  EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((R - M).norm(), 0, 1e-3);
}

}  // namespace dymslam
