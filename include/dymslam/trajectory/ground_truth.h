// Ground truth of the rendered dev sequences (see shared/docs/DATA.md):
// poses.txt + times.txt (left camera) and objects.txt
//   frame object_id <12 numbers of T_world_object, row-major 3x4> visible_pixels
// ('#' header), plus masks/%06d.png (0 static, k object k, 255 ignore).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dymslam/trajectory/trajectory.h"

namespace dymslam {

struct ObjectObservation {
  int frame = 0;
  double t = 0.0;
  SE3 T_world_object = SE3::Identity();
  int visible_pixels = 0;
};

// Per object id, observations sorted by frame.
using ObjectTracks = std::map<int, std::vector<ObjectObservation>>;

// Parses objects.txt text; `times` maps frame -> time (a frame outside it is
// an error). `name` is used in messages as name:line.
Result<ObjectTracks> parseObjects(const std::string& text, const std::vector<double>& times,
                                  const std::string& name);
Result<ObjectTracks> readObjects(const std::string& path, const std::vector<double>& times);

struct SequenceGroundTruth {
  Trajectory camera;      // T_world_cam per frame (index = frame)
  ObjectTracks objects;   // empty when there is no objects.txt
  std::string masks_dir;  // "<dir>/masks" when it exists, else empty
};

// Loads <dir>/poses.txt and <dir>/times.txt (required), <dir>/objects.txt
// and <dir>/masks/ (optional).
Result<SequenceGroundTruth> loadSequenceGroundTruth(const std::string& dir);

}  // namespace dymslam
