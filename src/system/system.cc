#include "dymslam/system/system.h"

#include <atomic>
#include <optional>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/logging.h"
#include "dymslam/core/param_reader.h"
#include "dymslam/pipeline/pipeline_module.h"
#include "dymslam/mapping/atlas.h"
#include "dymslam/mapping/local_mapper.h"
#include "dymslam/tracking/tracker.h"

namespace dymslam {

Status SystemParams::load(const cv::FileNode& root) {
  std::vector<std::string> errors;
  ParamReader r(root, "System.");
  int capacity = static_cast<int>(queue_capacity);
  r.readInt("queue_capacity", &capacity);
  if (capacity < 1) r.fail("queue_capacity", "must be >= 1");
  else queue_capacity = static_cast<std::size_t>(capacity);
  r.readBool("local_mapping", &local_mapping);
  r.readBool("map_feedback", &map_feedback);
  r.readInt("mapping_min_frames", &mapping_min_frames);
  if (mapping_min_frames < 1) r.fail("mapping_min_frames", "must be >= 1");
  errors = r.errors();
  for (Status s : {tracker.load(root), mapping.load(root)})
    if (!s) errors.push_back(s.message());
  if (!errors.empty()) return Error{joinMessages("", errors)};
  return check();
}

Status SystemParams::check() const {
  if (queue_capacity < 1) return Error{"System.queue_capacity must be >= 1"};
  if (mapping_min_frames < 1) return Error{"System.mapping_min_frames must be >= 1"};
  Status t = tracker.check();
  if (!t) return t;
  return mapping.check();
}

Result<SystemParams> loadSystemParams(const std::string& yaml_path) {
  SystemParams p;
  if (yaml_path.empty()) return p;
  cv::FileStorage fs;
  try {
    if (!fs.open(yaml_path, cv::FileStorage::READ))
      return Error{"cannot open settings file '" + yaml_path + "'"};
  } catch (const cv::Exception& e) {
    return Error{"settings file '" + yaml_path + "' is not valid YAML: " + e.what()};
  }
  Status s = p.load(fs.root());
  if (!s) return Error{"settings file '" + yaml_path + "': " + s.message()};
  return p;
}

namespace {

// The tracking stage's output message.
struct TrackingOutput {
  std::uint64_t index = 0;
  double timestamp = 0;
  bool skipped = false;
  std::shared_ptr<const TrackedFrame> frame;  // null when skipped
};

using KeyframeMsg = std::shared_ptr<const TrackedFrame>;
using MapUpdateMsg = std::shared_ptr<const MapUpdate>;

}  // namespace

struct System::Impl {
  Impl(const StereoRig& rig, SystemParams p, SystemOptions o, RunWriter* w, Profiler* prof)
      : params(std::move(p)),
        options(o),
        writer(w),
        profiler(prof),
        tracker(rig, params.tracker, prof),
        mapper(&atlas, rig, params.mapping, prof) {
    const std::size_t cap = options.sequential ? 2 : params.queue_capacity;
    input = std::make_shared<SpscQueue<InputFrame>>(cap, options.input_policy, "input");
    tracked = std::make_shared<SpscQueue<TrackingOutput>>(cap, QueuePolicy::kBlock, "tracked");
    tracking = std::make_unique<PipelineModule<InputFrame, TrackingOutput>>(
        "tracking", [this](InputFrame&& in) { return track(std::move(in)); }, input, profiler);
    tracking->addOutput(tracked);
    sink = std::make_unique<PipelineModule<TrackingOutput, int>>(
        "output", [this](TrackingOutput&& t) { return write(std::move(t)); }, tracked, nullptr);
    StopToken token = StopToken::followingSignals();
    tracking->setStopToken(token);
    sink->setStopToken(token);
    modules = {tracking.get(), sink.get()};
    if (params.local_mapping) {
      keyframes = std::make_shared<SpscQueue<KeyframeMsg>>(cap, QueuePolicy::kBlock, "keyframes");
      // Feedback edge: keep the newest update, so the tracking <-> mapping cycle never blocks.
      map_updates = std::make_shared<SpscQueue<MapUpdateMsg>>(1, QueuePolicy::kKeepNewest, "map_updates");
      tracking->addOutput<KeyframeMsg>(keyframes, [this](const TrackingOutput& t) -> std::optional<KeyframeMsg> {
        if (!t.frame || !t.frame->is_keyframe) return std::nullopt;
        if (last_mapped >= 0 && static_cast<long long>(t.index) - last_mapped < params.mapping_min_frames)
          return std::nullopt;
        last_mapped = static_cast<long long>(t.index);
        new_keyframe.store(true, std::memory_order_release);  // cuts a running BA short
        return t.frame;
      });
      mapping = std::make_unique<PipelineModule<KeyframeMsg, MapUpdateMsg>>(
          "local_mapping", [this](KeyframeMsg&& kf) { return mapKeyframe(std::move(kf)); }, keyframes, profiler);
      mapping->addOutput(map_updates);
      mapping->setStopToken(token);
      modules.push_back(mapping.get());
    }
  }

  std::optional<MapUpdateMsg> mapKeyframe(KeyframeMsg&& kf) {
    // In sequential mode nothing runs during the solve, so the flag only matters threaded.
    new_keyframe.store(false, std::memory_order_release);
    Result<MapUpdate> u = mapper.insertKeyframe(*kf, Atlas::kWorldMap, options.sequential ? nullptr : &new_keyframe);
    if (!u) {
      LOG_WARN << "local mapping: keyframe " << kf->index << " rejected: " << u.message();
      return std::nullopt;
    }
    keyframes_mapped.fetch_add(1, std::memory_order_relaxed);
    return std::make_shared<const MapUpdate>(std::move(u.value()));
  }

  std::optional<TrackingOutput> track(InputFrame&& in) {
    TrackingOutput out;
    out.index = in.frame.index;
    out.timestamp = in.frame.timestamp;
    out.skipped = in.skipped;
    if (map_updates && params.map_feedback) {
      if (auto u = map_updates->tryPopLatest()) tracker.applyMapPoints((*u)->points);
    }
    if (!in.skipped) out.frame = std::make_shared<const TrackedFrame>(tracker.track(in.frame));
    return out;
  }

  std::optional<int> write(TrackingOutput&& t) {
    bool estimated = false;
    SE3 T = SE3::Identity();
    if (t.frame) {
      const TrackingState s = t.frame->state;
      estimated = s != TrackingState::kLost;
      if (s == TrackingState::kLost) {
        ++frames_lost;
        if (!was_lost) ++losses;
      }
      was_lost = s == TrackingState::kLost;
      T = t.frame->T_world_camera;
    }
    Status st = writer ? writer->writeCameraPose(t.index, t.timestamp, T, estimated) : Status::Ok();
    if (!st) throw std::runtime_error(st.message());
    if (options.on_pose) options.on_pose(t.index, t.timestamp, estimated);
    written.fetch_add(1, std::memory_order_relaxed);
    if (!t.skipped) processed.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }

  SystemParams params;
  SystemOptions options;
  RunWriter* writer;
  Profiler* profiler;
  Tracker tracker;
  Atlas atlas;
  LocalMapper mapper;
  std::shared_ptr<SpscQueue<InputFrame>> input;
  std::shared_ptr<SpscQueue<TrackingOutput>> tracked;
  std::unique_ptr<PipelineModule<InputFrame, TrackingOutput>> tracking;
  std::unique_ptr<PipelineModule<TrackingOutput, int>> sink;
  std::shared_ptr<SpscQueue<KeyframeMsg>> keyframes;
  std::shared_ptr<SpscQueue<MapUpdateMsg>> map_updates;
  std::unique_ptr<PipelineModule<KeyframeMsg, MapUpdateMsg>> mapping;
  std::atomic<bool> new_keyframe{false};
  long long last_mapped = -1;  // frame index of the last keyframe sent to mapping (tracking thread)
  std::atomic<std::uint64_t> keyframes_mapped{0};
  ModuleList modules;
  bool started = false, finished = false, was_lost = false;
  std::atomic<std::uint64_t> written{0}, processed{0}, frames_lost{0}, losses{0};
};

System::System(const StereoRig& rig, SystemParams params, SystemOptions options, RunWriter* writer,
               Profiler* profiler)
    : impl_(std::make_unique<Impl>(rig, std::move(params), options, writer, profiler)) {}

System::~System() { stop(); }

Status System::start() {
  if (impl_->started) return Error{"System::start called twice"};
  impl_->started = true;
  if (impl_->options.sequential) return Status::Ok();
  return startAll(impl_->modules);
}

bool System::feed(InputFrame&& input) {
  if (!impl_->started || impl_->finished) return false;
  if (!impl_->input->push(std::move(input))) return false;
  if (impl_->options.sequential) {
    spinUntilIdle(impl_->modules);
    return !firstFailure(impl_->modules).ok() ? false : !impl_->tracking->ended();
  }
  return true;
}

Status System::finish() {
  if (impl_->finished) return firstFailure(impl_->modules);
  impl_->finished = true;
  impl_->input->close();
  if (impl_->options.sequential) return runSequential(impl_->modules);
  return joinAll(impl_->modules);
}

void System::stop() {
  if (!impl_ || !impl_->started) return;
  impl_->finished = true;
  impl_->input->close();
  stopAll(impl_->modules);
}

RunSummary System::summary() const {
  RunSummary s;
  s.frames_processed = impl_->processed.load();
  s.frames_dropped = impl_->input->dropped();
  s.tracking_losses = impl_->losses.load();
  s.frames_lost = impl_->frames_lost.load();
  s.maps = 1;
  s.mode = impl_->options.sequential ? "sequential" : "threaded";
  return s;
}

std::uint64_t System::framesWritten() const { return impl_->written.load(); }
std::uint64_t System::keyframesMapped() const { return impl_->keyframes_mapped.load(); }

}  // namespace dymslam
