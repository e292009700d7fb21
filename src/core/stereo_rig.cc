#include "dymslam/core/stereo_rig.h"

#include <cmath>

namespace dymslam {

Status StereoRig::check() const {
  auto bad = [](const std::string& what) { return Status(Error{"invalid stereo rig: " + what}); };
  if (width <= 0 || height <= 0) return bad("image size must be positive");
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    return bad("focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy)) return bad("principal point must be finite");
  if (!(baseline > 0) || !std::isfinite(baseline))
    return bad("baseline must be positive and finite (got " + std::to_string(baseline) + " m)");
  if (baseline > 10) return bad("baseline " + std::to_string(baseline) + " m is implausible (expected metres)");
  return Status::Ok();
}

}  // namespace dymslam
