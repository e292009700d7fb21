// The run output directory written by the SLAM system (the contract):
//   RUN/camera_tum.txt                    T_world_camera (world = left cam at frame 0)
//   RUN/camera_kitti.txt                  one line per input frame (not needed here)
//   RUN/objects/<id>/trajectory_tum.txt   T_world_object per tracked frame, id >= 1
//   RUN/masks/%06d.png                    label image (0 static, k = object k), 8/16-bit
#pragma once

#include <map>
#include <string>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

struct RunOutput {
  Trajectory camera;
  std::map<int, Trajectory> objects;  // estimated id -> trajectory
  std::string masks_dir;              // empty when RUN/masks/ does not exist
};

// camera_tum.txt is required; objects/ and masks/ are optional. A directory
// under objects/ whose name is not a positive integer is an error.
Result<RunOutput> loadRunOutput(const std::string& dir);

// "<dir>/%06d.png" for frame f.
std::string maskPath(const std::string& dir, int frame);

}  // namespace dymslam
