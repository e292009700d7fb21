// System: wires the pipeline stages and runs them threaded or sequentially.
//
//   input -> tracking -> segmentation -> output (camera and object trajectories)
//                                     -> local mapping (keyframes: Atlas + local BA)
//                                     -> dense fusion (masks, static map, object models)
//   feedback to tracking: segmentation's per-track labels (static features only for
//   the pose) and local mapping's refined points (System.map_feedback).
//
// Threaded mode: one thread per module, lock-free SPSC queues between them
// (policy per edge: kBlock offline, kKeepNewest for the live input). Sequential
// mode: the same modules spun in the caller's thread after every frame, so a run
// is deterministic. Segmentation, local BA and dense fusion attach to the
// tracking output as their issues land (see README "Architecture").
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/profiler.h"
#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/output/run_writer.h"
#include "dymslam/pipeline/spsc_queue.h"
#include "dymslam/dense/dense_params.h"
#include "dymslam/mapping/local_mapper_params.h"
#include "dymslam/segmentation/segmentation_params.h"
#include "dymslam/tracking/tracker_params.h"

namespace dymslam {

struct SystemParams {
  TrackerParams tracker;
  LocalMapperParams mapping;
  SegmentationParams segmenter;
  DenseParams dense_params;
  bool segmentation = true;        // System.segmentation: multi-motion segmentation + objects
  bool dense = true;               // System.dense: masks, static map, object models
  int save_maps_every_keyframes = 10;  // System.save_maps_every_keyframes (0: only at the end)
  int scene_every_frames = 0;      // System.scene_every_frames: scene/%06d.ply (0: off)
  bool feature_labels = true;      // System.feature_labels: feature_labels.txt (a line per feature and frame)
  // System.velocity_window_s: the objects' velocity.txt / prediction.txt are fitted over the
  // poses of the last this many seconds (> 0; at least 3 poses are needed for a value; see
  // output/object_velocity.h).
  double velocity_window_s = 0.5;
  int dense_keyframe_gap = 5;      // System.dense_keyframe_gap: frames between fused keyframes
  int dense_nice = 5;              // System.dense_nice: the dense thread's nice increment (Linux; 0: none),
                                   // so that tracking and segmentation get the cores first
  bool local_mapping = true;       // System.local_mapping: run the local-mapping (BA) stage
  // System.wait_for_labels: threaded, tracking waits (up to System.labels_wait_ms) for the
  // segmentation's labels of the frame before, as the sequential mode has them (slow objects
  // need them fresh); past that it goes on with older ones rather than stall.
  bool wait_for_labels = true;
  int labels_wait_ms = 500;
  // System.map_feedback: tracking takes the BA-refined points. Off by default: on the
  // dev sequences the tracker's own per-frame fusion of every observation is already
  // more accurate than the keyframe-only BA (see README "Status").
  bool map_feedback = false;
  // System.mapping_min_frames: a tracking keyframe goes to local mapping only when at
  // least this many frames passed since the last mapped one (bounds the BA's CPU share).
  int mapping_min_frames = 5;
  std::size_t queue_capacity = 4;  // items per edge in threaded mode
  // Reads the "System.*" keys and each module's keys; reports every bad value.
  Status load(const cv::FileNode& root);
  Status check() const;
};

// Reads the module parameters from a settings YAML (missing keys keep their
// defaults); empty path = defaults.
Result<SystemParams> loadSystemParams(const std::string& yaml_path);

struct SystemOptions {
  bool sequential = false;
  QueuePolicy input_policy = QueuePolicy::kBlock;  // kKeepNewest for live cameras
  // Called in the output stage right after a frame's camera pose is written (live
  // latency measurement); may be empty.
  std::function<void(std::uint64_t index, double timestamp, bool estimated)> on_pose;
  // Called in the tracking stage as soon as a frame's camera pose is estimated, before
  // segmentation, mapping and output (on the tracking thread when threaded); for a robot's
  // control loop and the live latency of the camera pose. May be empty.
  std::function<void(std::uint64_t index, double timestamp, bool estimated)> on_camera_pose;
};

// One input item: a frame, or the index/time of an input frame that could not be read.
struct InputFrame {
  StereoFrame frame;
  bool skipped = false;
};

class System {
 public:
  System(const StereoRig& rig, SystemParams params, SystemOptions options, RunWriter* writer,
         Profiler* profiler);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  Status start();
  // Hands one frame to the pipeline (threaded: enqueues, blocking or dropping by
  // policy; sequential: processes it before returning). False once the pipeline
  // has ended (a stage failed or a stop was requested): see finish().
  bool feed(InputFrame&& input);
  // End of input: drains every stage, joins the threads, returns the first failure.
  Status finish();
  // Ends now (Ctrl-C): stops the stages; what was written stays written.
  void stop();

  // Counters so far (frames processed, dropped, tracking losses).
  RunSummary summary() const;
  std::uint64_t framesWritten() const;
  std::uint64_t keyframesMapped() const;
  std::uint64_t objectsFound() const;
  // Keyframes added to the objects' own Atlas maps (one per object seen in a mapped keyframe).
  std::uint64_t objectKeyframesMapped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dymslam
