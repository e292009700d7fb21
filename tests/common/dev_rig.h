// The rig of the rendered dev sequences (ZED VGA size: 672x376, fx = fy = 350,
// principal point at the image centre, baseline 0.12 m), shared by the tests.
#pragma once

#include "dymslam/core/stereo_rig.h"

namespace dymslam::test {

inline StereoRig devRig() {
  StereoRig r;
  r.width = 672;
  r.height = 376;
  r.fx = r.fy = 350;
  r.cx = 335.5;
  r.cy = 187.5;
  r.baseline = 0.12;
  return r;
}

}  // namespace dymslam::test
