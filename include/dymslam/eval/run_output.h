// The run output directory written by the SLAM system (the contract):
//   RUN/camera_tum.txt                    T_world_camera (world = left cam at frame 0)
//   RUN/camera_kitti.txt                  one line per input frame (not needed here)
//   RUN/objects/<id>/trajectory_tum.txt   T_world_object per tracked frame, id >= 1
//   RUN/objects/<id>/velocity.txt         t vx vy vz wx wy wz sigma_v sigma_w per frame (nan: none)
//   RUN/objects/<id>/prediction.txt       t t_ahead x y z (the origin predicted at t + t_ahead)
//   RUN/masks/%06d.png                    label image (0 static, k = object k), 8/16-bit
//   RUN/static_map.ply                    static map, world frame (binary PLY, see core/ply_io.h)
//   RUN/objects/<id>/model.ply            object model, in the estimated object frame
//   RUN/feature_labels.txt                per frame and feature: frame track_id u v disparity label
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

// A line of velocity.txt (world frame; values may be NaN: no estimate at that frame).
struct VelocityRow {
  double t = 0;
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();  // m/s, rad/s
  double sigma_v = 0, sigma_w = 0;
};
// A line of prediction.txt.
struct PredictionRow {
  double t = 0, t_ahead = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct RunOutput {
  Trajectory camera;
  std::map<int, Trajectory> objects;         // estimated id -> trajectory
  std::map<int, std::vector<VelocityRow>> velocities;     // estimated id -> velocity.txt (existing)
  std::map<int, std::vector<PredictionRow>> predictions;  // estimated id -> prediction.txt (existing)
  std::string masks_dir;                     // empty when RUN/masks/ does not exist
  std::string static_map_ply;                // empty when RUN/static_map.ply does not exist
  std::string feature_labels;                // empty when RUN/feature_labels.txt does not exist
  std::map<int, std::string> object_models;  // estimated id -> objects/<id>/model.ply (existing)
};

// camera_tum.txt is required; objects/ (with velocity.txt, prediction.txt), masks/ and the PLY
// files are optional (only their paths are recorded here). A malformed line is an error that
// names file:line. A directory
// under objects/ whose name is not a positive integer is an error.
Result<RunOutput> loadRunOutput(const std::string& dir);

// velocity.txt / prediction.txt text ('#' lines and blank lines skipped; "nan" allowed).
Result<std::vector<VelocityRow>> parseVelocity(const std::string& text, const std::string& name);
Result<std::vector<PredictionRow>> parsePrediction(const std::string& text, const std::string& name);

// "<dir>/%06d.png" for frame f.
std::string maskPath(const std::string& dir, int frame);

}  // namespace dymslam
