// The run output directory written by the SLAM system (the contract):
//   RUN/camera_tum.txt                    T_world_camera (world = left cam at frame 0)
//   RUN/camera_kitti.txt                  one line per input frame (not needed here)
//   RUN/objects/<id>/trajectory_tum.txt   T_world_object per tracked frame, id >= 1
//   RUN/masks/%06d.png                    label image (0 static, k = object k), 8/16-bit
//   RUN/static_map.ply                    static map, world frame (binary PLY, see core/ply_io.h)
//   RUN/objects/<id>/model.ply            object model, in the estimated object frame
//   RUN/feature_labels.txt                per frame and feature: frame track_id u v disparity label
#pragma once

#include <map>
#include <string>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

struct RunOutput {
  Trajectory camera;
  std::map<int, Trajectory> objects;         // estimated id -> trajectory
  std::string masks_dir;                     // empty when RUN/masks/ does not exist
  std::string static_map_ply;                // empty when RUN/static_map.ply does not exist
  std::string feature_labels;                // empty when RUN/feature_labels.txt does not exist
  std::map<int, std::string> object_models;  // estimated id -> objects/<id>/model.ply (existing)
};

// camera_tum.txt is required; objects/, masks/ and the PLY files are optional (only their
// paths are recorded here). A directory
// under objects/ whose name is not a positive integer is an error.
Result<RunOutput> loadRunOutput(const std::string& dir);

// "<dir>/%06d.png" for frame f.
std::string maskPath(const std::string& dir, int frame);

}  // namespace dymslam
