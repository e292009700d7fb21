// The rig of the rendered dev sequences (ZED VGA size: 672x376, fx = fy = 350,
// principal point at the image centre, baseline 0.12 m), shared by the tests.
#pragma once

#include "dymslam/core/stereo_rig.h"

namespace dymslam::test {

// A rectified rig of w x h px, fx = fy = f, principal point at the image centre.
inline StereoRig centredRig(int w, int h, double f, double baseline) {
  StereoRig r;
  r.width = w;
  r.height = h;
  r.fx = r.fy = f;
  r.cx = (w - 1) / 2.0;
  r.cy = (h - 1) / 2.0;
  r.baseline = baseline;
  return r;
}

inline StereoRig devRig() { return centredRig(672, 376, 350, 0.12); }

}  // namespace dymslam::test
