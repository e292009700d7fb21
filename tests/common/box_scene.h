// A ray-cast stereo test scene: a textured box (a cube of half size `half`, its frame at its
// centre) in front of a textured wall at z = wall_z, optionally on a static textured pedestal,
// seen by a pinhole camera at x = cam_x looking down +z (the camera frame is the world).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "common/dev_rig.h"
#include "common/ray_cast.h"
#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam::test {

struct BoxScene {
  StereoRig rig = centredRig(320, 240, 300, 0.12);
  Eigen::Vector3d half{0.2, 0.2, 0.2};
  double wall_z = 3.5;
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pedestal;  // box lo, hi (static)

  // Grey image with the box at T_camera_object; `object` (optional): per pixel whether it sees the box.
  cv::Mat render(const SE3& T_co, double cam_x, cv::Mat* object = nullptr) const {
    cv::Mat img(rig.height, rig.width, CV_8U), obj(rig.height, rig.width, CV_8U, cv::Scalar(0));
    const SE3 T_oc = T_co.inverse();
    for (int v = 0; v < rig.height; ++v)
      for (int u = 0; u < rig.width; ++u) {
        const Eigen::Vector3d o(cam_x, 0, 0), d((u - rig.cx) / rig.fx, (v - rig.cy) / rig.fy, 1.0);
        double best = (wall_z - o.z()) / d.z();
        double val = valueNoise(o + best * d, 11);
        if (pedestal)
          if (auto t = hitBox(o, d, pedestal->first, pedestal->second); t && *t < best) {
            best = *t;
            val = valueNoise(o + best * d, 23);
          }
        const Eigen::Vector3d oo = T_oc * o, dd = T_oc.linear() * d;
        if (auto t = hitBox(oo, dd, -half, half); t && *t < best) {
          best = *t;
          val = valueNoise(oo + best * dd, 37);
          obj.at<std::uint8_t>(v, u) = 255;
        }
        img.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::clamp(val, 0.0, 255.0));
      }
    if (object) *object = obj;
    return img;
  }
};

}  // namespace dymslam::test
