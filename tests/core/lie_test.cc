#include "dymslam/core/lie.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dymslam {

TEST(LieTest, So3ExpLogRoundTripOverTheRange) {
  for (double a : {0.0, 1e-9, 1e-4, 0.3, 1.5, 3.0, M_PI - 1e-6}) {
    const Eigen::Vector3d w = a * Eigen::Vector3d(1, -2, 3).normalized();
    EXPECT_NEAR((so3Log(so3Exp(w)) - w).norm(), 0.0, 1e-9) << a;
    EXPECT_NEAR((so3Exp(w) - Eigen::AngleAxisd(a, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix()).norm(),
                0.0, 1e-12)
        << a;
  }
}

TEST(LieTest, Se3ExpIsTheConstantTwistMotion) {
  // A point on a turntable: rotating at w about the vertical axis through c, moving up at h.
  const Eigen::Vector3d w(0, 0, 0.8), c(1, 2, 0);
  const double h = 0.3;
  Twist xi;
  xi.tail<3>() = w;
  xi.head<3>() = -w.cross(c) + Eigen::Vector3d(0, 0, h);  // velocity of the world origin
  const Eigen::Vector3d p(1.5, 2, 0.1);
  const double t = 1.7;
  const Eigen::Vector3d expected = c + so3Exp(t * w) * (p - c) + Eigen::Vector3d(0, 0, h * t);
  EXPECT_NEAR((se3Exp(t * xi) * p - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR((se3Log(se3Exp(t * xi)) - t * xi).norm(), 0.0, 1e-12);
  for (double s : {0.0, 1e-8, 1e-3}) {  // near zero rotation
    Twist x = xi;
    x.tail<3>() *= s;
    EXPECT_NEAR((se3Log(se3Exp(x)) - x).norm(), 0.0, 1e-12) << s;
  }
}

}  // namespace dymslam
