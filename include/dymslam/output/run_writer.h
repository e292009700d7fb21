// The run's output directory (the contract other tools read): trajectories
// written as they are made (a line per frame, flushed), JSON reports replaced
// atomically. See README "Outputs".
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/core/profiler.h"
#include "dymslam/core/result.h"
#include "dymslam/output/object_velocity.h"

namespace dymslam {

// A text file that is appended to and flushed line by line.
class LineFile {
 public:
  static Result<std::unique_ptr<LineFile>> open(const std::string& path);
  ~LineFile();
  Status append(const std::string& line);  // adds '\n' and flushes
  const std::string& path() const { return path_; }

 private:
  LineFile(std::FILE* f, std::string path) : f_(f), path_(std::move(path)) {}
  std::FILE* f_;
  std::string path_;
};

struct RunSummary {
  std::uint64_t frames_total = 0;      // frames in the input
  std::uint64_t frames_processed = 0;  // frames that reached tracking
  std::uint64_t frames_skipped = 0;    // unreadable input frames skipped
  std::uint64_t frames_dropped = 0;    // live mode: dropped because the system fell behind
  std::uint64_t dense_frames_dropped = 0;  // live mode: frames the dense stage skipped (no mask)
  std::uint64_t tracking_losses = 0;   // times tracking was lost (ok -> lost)
  std::uint64_t frames_lost = 0;       // frames without a pose estimate
  std::uint64_t maps = 0;              // maps in the Atlas (1 + restarts)
  std::uint64_t objects = 0;           // moving objects found
  double wall_s = 0;
  bool interrupted = false;  // stopped by Ctrl-C / SIGTERM
  std::string sequence;
  std::string mode;  // "threaded" | "sequential" | "live"
};

// One feature of a frame with its motion label, as feature_labels.txt has it.
struct LabelledFeature {
  long track_id = -1;     // stable along the feature's track (-1: none)
  float u = 0, v = 0;     // left-image pixel
  float disparity = -1;   // u_left - u_right (-1: no stereo match)
  int label = 0;          // 0 static, k = object k, -1 unknown
};

// Copies the counts the system keeps (processed, dropped, losses, maps, objects, mode) from
// System::summary() into a front-end's summary; the front-end's own fields are left alone.
void takeSystemCounts(const RunSummary& system, RunSummary* run);

class RunWriter {
 public:
  // Creates the output directory (error if it cannot be created or written). Outputs of an
  // earlier run there (masks/NNNNNN.png, scene/NNNNNN.ply, objects/<id>/ (trajectory, velocity,
  // prediction, model), static_map.ply, the JSON reports) are removed first, so none is taken
  // for this run's; their count goes to `earlier_removed`. Other files are left alone.
  // An empty `dir` is an error (it would resolve to the working directory).
  static Result<std::unique_ptr<RunWriter>> create(const std::string& dir, int* earlier_removed = nullptr);
  // Error if the output directory `dir` is the directory `other` (the input sequence, a
  // recording), lies inside it or holds it: clearing earlier outputs there would remove the
  // sequence's own files (masks/ of a dev sequence). `what` names `other` in the message.
  static Status checkApart(const std::string& dir, const std::string& other, const std::string& what);

  // Camera pose of one input frame (T_world_camera). `estimated` is false for a
  // frame without an estimate (it then gets only its camera_kitti.txt line, the
  // last pose repeated, to keep one line per input frame).
  Status writeCameraPose(std::uint64_t frame, double timestamp, const SE3& T_world_camera,
                         bool estimated);
  // T_world_object of object `id` (>= 1) at one frame, in time order per object (an object's
  // poses recovered late for earlier frames come before its pose of the current frame). Also
  // writes the object's velocity.txt line and prediction.txt lines for that frame, from its
  // poses written up to it (see object_velocity.h).
  Status writeObjectPose(int id, double timestamp, const SE3& T_world_object);
  // The velocity fit's settings (System.velocity_window_s); before the first object pose.
  void setVelocityParams(const ObjectVelocityParams& params) { velocity_params_ = params; }

  // The features of one frame with their labels: a line each in feature_labels.txt
  // ("frame track_id u v disparity label"), the frame's lines flushed together.
  Status writeFeatureLabels(std::uint64_t frame, const std::vector<LabelledFeature>& features);

  Status writeTiming(const Profiler& profiler, const RunSummary& summary) const;
  Status writeSummary(const RunSummary& summary) const;

  const std::string& dir() const { return dir_; }

 private:
  explicit RunWriter(std::string dir) : dir_(std::move(dir)) {}
  std::string dir_;
  std::unique_ptr<LineFile> tum_, kitti_, labels_;
  struct ObjectFiles {
    std::unique_ptr<LineFile> trajectory, velocity, prediction;
    ObjectVelocityTracker velocity_tracker;
  };
  std::map<int, ObjectFiles> objects_;
  ObjectVelocityParams velocity_params_;
  SE3 last_pose_ = SE3::Identity();
};

// JSON text of the timing report: per stage count/mean/median/p95/max ms,
// frames/s, dropped frames.
std::string timingJson(const Profiler& profiler, const RunSummary& summary);
std::string summaryJson(const RunSummary& summary);

}  // namespace dymslam
