#include "dymslam/system/system.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "dense_stage.h"
#include "dymslam/core/logging.h"
#include "dymslam/mapping/atlas.h"
#include "dymslam/mapping/local_mapper.h"
#include "dymslam/pipeline/pipeline_module.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/tracking/tracker.h"
#include "messages.h"

namespace dymslam {

namespace {
// Raises the calling thread's nice value by `inc` (Linux: per thread); failures are ignored
// (the thread runs at normal priority).
void lowerThreadPriority(int inc) {
#ifdef __linux__
  if (inc <= 0) return;
  const pid_t tid = static_cast<pid_t>(::syscall(SYS_gettid));
  errno = 0;
  const int cur = ::getpriority(PRIO_PROCESS, static_cast<id_t>(tid));
  if (errno == 0) ::setpriority(PRIO_PROCESS, static_cast<id_t>(tid), std::min(19, cur + inc));
#else
  (void)inc;
#endif
}
}  // namespace

namespace {
// A keyframe for local mapping: the labelled frame and (when segmentation runs) the objects
// seen in it, whose keyframes go to their own maps in the Atlas.
struct KeyframeJob {
  std::shared_ptr<const TrackedFrame> frame;
  std::shared_ptr<const ObjectFrameResult> objects;
};
using KeyframeMsg = std::shared_ptr<const KeyframeJob>;
using MapUpdateMsg = std::shared_ptr<const MapUpdate>;
// The segmentation's track labels of one frame, fed back to tracking.
struct TrackLabels {
  std::uint64_t index = 0;
  std::map<long, int> labels;  // track -> 0 static / object id
};
using LabelsMsg = std::shared_ptr<const TrackLabels>;
template <class T>
using Queue = SpscQueue<T>;
}  // namespace

struct System::Impl {
  Impl(const StereoRig& r, SystemParams p, SystemOptions o, RunWriter* w, Profiler* prof)
      : rig(r),
        params(std::move(p)),
        options(o),
        writer(w),
        profiler(prof),
        tracker(rig, params.tracker, prof),
        mapper(&atlas, rig, params.mapping, prof),
        segmenter(params.segmenter),
        object_tracker(params.segmenter) {
    if (writer) {
      ObjectVelocityParams vp;
      vp.window_s = params.velocity_window_s;
      writer->setVelocityParams(vp);
    }
    const std::size_t cap = options.sequential ? 2 : params.queue_capacity;
    const StopToken token = StopToken::followingSignals();
    input = std::make_shared<Queue<InputFrame>>(cap, options.input_policy, "input");
    // Live: a short edge into the segmentation (the slowest per-frame stage on small machines),
    // so frames wait at the camera (where the newest is kept) instead of queueing up latency.
    const bool live = options.input_policy == QueuePolicy::kKeepNewest;
    tracked = std::make_shared<Queue<FrameMsg>>(live ? 1 : cap, QueuePolicy::kBlock, "tracked");
    tracking = std::make_unique<PipelineModule<InputFrame, FrameMsg>>(
        "tracking", [this](InputFrame&& in) { return track(std::move(in)); }, input, profiler);
    modules.push_back(tracking.get());

    // The stage whose output feeds the output sink, mapping and dense fusion.
    PipelineModule<FrameMsg, FrameMsg>* last = nullptr;
    if (params.segmentation) {
      tracking->addOutput(tracked);
      labels_feedback = std::make_shared<Queue<LabelsMsg>>(1, QueuePolicy::kKeepNewest, "labels");
      segmentation = std::make_unique<PipelineModule<FrameMsg, FrameMsg>>(
          "segmentation", [this](FrameMsg&& m) { return segment(std::move(m)); }, tracked, profiler);
      segmentation->addOutput<LabelsMsg>(labels_feedback, [](const FrameMsg& m) -> std::optional<LabelsMsg> {
        TrackLabels l;  // (empty for a frame without objects: it still says the frame is done)
        l.index = m.index;
        if (m.objects) l.labels = m.objects->track_labels;
        return std::make_shared<const TrackLabels>(std::move(l));
      });
      modules.push_back(segmentation.get());
      last = segmentation.get();
    }
    auto feed_from = [&](auto queue) {
      if (last)
        last->addOutput(queue);
      else
        tracking->addOutput(queue);
    };
    if (params.local_mapping) {
      keyframes = std::make_shared<Queue<KeyframeMsg>>(cap, QueuePolicy::kBlock, "keyframes");
      // Feedback edge: keep the newest update, so the tracking <-> mapping cycle never blocks.
      map_updates = std::make_shared<Queue<MapUpdateMsg>>(1, QueuePolicy::kKeepNewest, "map_updates");
      auto to_keyframe = [this](const FrameMsg& m) -> std::optional<KeyframeMsg> {
        if (!m.frame || !m.frame->is_keyframe) return std::nullopt;
        if (last_mapped >= 0 && static_cast<long long>(m.index) - last_mapped < params.mapping_min_frames)
          return std::nullopt;
        last_mapped = static_cast<long long>(m.index);
        new_keyframe.store(true, std::memory_order_release);  // cuts a running BA short
        return std::make_shared<const KeyframeJob>(KeyframeJob{m.frame, m.objects});
      };
      if (last)
        last->addOutput<KeyframeMsg>(keyframes, to_keyframe);
      else
        tracking->addOutput<KeyframeMsg>(keyframes, to_keyframe);
      mapping = std::make_unique<PipelineModule<KeyframeMsg, MapUpdateMsg>>(
          "local_mapping", [this](KeyframeMsg&& kf) { return mapKeyframe(std::move(kf)); }, keyframes, profiler);
      mapping->addOutput(map_updates);
      modules.push_back(mapping.get());
    }
    if (params.dense) {
      // Live: dense fusion may fall behind without holding up tracking (it keeps the newest frame).
      const QueuePolicy policy = options.input_policy == QueuePolicy::kKeepNewest ? QueuePolicy::kKeepNewest
                                                                                  : QueuePolicy::kBlock;
      to_dense = std::make_shared<Queue<FrameMsg>>(cap, policy, "dense");
      feed_from(to_dense);
      DenseStageOptions dopts;
      dopts.output_dir = writer ? writer->dir() : std::string();
      dopts.save_every_keyframes = params.save_maps_every_keyframes;
      dopts.scene_every_frames = params.scene_every_frames;
      dopts.keyframe_gap = params.dense_keyframe_gap;
      if (writer) {
        // (its constructor makes the output folders: a failure there is start()'s error, not an
        // exception out of System's constructor)
        try {
          dense_stage = std::make_unique<DenseStage>(rig, params.dense_params, dopts, profiler);
        } catch (const std::exception& e) {
          init_error = Error{std::string("dense stage: ") + e.what()};
        }
      }
      dense = std::make_unique<PipelineModule<FrameMsg, int>>(
          "dense", [this, nice = options.sequential ? 0 : params.dense_nice, niced = false](FrameMsg&& m) mutable -> std::optional<int> {
            if (!niced) {  // background work: lower this thread's priority once (threaded runs only)
              niced = true;
              lowerThreadPriority(nice);
            }
            if (dense_stage) dense_stage->process(m);
            return std::nullopt;
          },
          to_dense, profiler);
      modules.push_back(dense.get());
    }
    to_sink = std::make_shared<Queue<FrameMsg>>(cap, QueuePolicy::kBlock, "output");
    feed_from(to_sink);
    sink = std::make_unique<PipelineModule<FrameMsg, int>>(
        "output", [this](FrameMsg&& m) { return write(std::move(m)); }, to_sink, nullptr);
    modules.push_back(sink.get());
    for (ModuleBase* m : modules) m->setStopToken(token);
  }

  // The newest labels from the segmentation; threaded with wait_for_labels, those of the last
  // frame sent to it (waiting up to labels_wait_ms: the run goes on without them rather than stall).
  void applyLabels() {
    std::optional<LabelsMsg> l = labels_feedback->tryPopLatest();
    if (l) {
      tracker.setStaticLabels((*l)->labels);
      labels_index = (*l)->index;
    }
    if (options.sequential || !params.wait_for_labels || !last_sent) return;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(params.labels_wait_ms);
    while ((!labels_index || *labels_index < *last_sent) && std::chrono::steady_clock::now() < deadline) {
      if (auto m = labels_feedback->popFor(std::chrono::milliseconds(20))) {
        tracker.setStaticLabels((*m)->labels);
        labels_index = (*m)->index;
      } else if (labels_feedback->closed()) {
        return;
      }
    }
  }

  std::optional<FrameMsg> track(InputFrame&& in) {
    FrameMsg out;
    out.index = in.frame.index;
    out.timestamp = in.frame.timestamp;
    out.skipped = in.skipped;
    if (labels_feedback) applyLabels();
    if (map_updates) {
      auto u = map_updates->tryPopLatest();  // drained either way
      if (u && params.map_feedback) tracker.applyMapPoints((*u)->points);
    }
    if (!in.skipped) {
      out.frame = std::make_shared<const TrackedFrame>(tracker.track(in.frame));
      if (options.on_camera_pose)
        options.on_camera_pose(out.index, out.timestamp, out.frame->state != TrackingState::kLost);
      out.left = in.frame.left;
      out.right = in.frame.right;
    }
    last_sent = out.index;
    return out;
  }

  std::optional<FrameMsg> segment(FrameMsg&& m) {
    if (m.skipped || !m.frame) return std::move(m);
    const SegmentationResult seg = [&] {
      ScopedTimer t(profiler, "seg.segment");
      return segmenter.segment(*m.frame, rig);
    }();
    auto result = [&] {
      ScopedTimer t(profiler, "seg.objects");
      return std::make_shared<const ObjectFrameResult>(object_tracker.update(*m.frame, seg, rig));
    }();
    // The frame with its features labelled (0 static, k object k, -1 unknown).
    auto labelled = std::make_shared<TrackedFrame>(*m.frame);
    for (std::size_t i = 0; i < labelled->features.size() && i < result->feature_labels.size(); ++i)
      labelled->features[i].label = result->feature_labels[i];
    m.frame = std::move(labelled);
    m.objects = std::move(result);
    return std::move(m);
  }

  std::optional<MapUpdateMsg> mapKeyframe(KeyframeMsg&& job) {
    // In sequential mode nothing runs during the solve, so the flag only matters threaded.
    new_keyframe.store(false, std::memory_order_release);
    const TrackedFrame& kf = *job->frame;
    // Tracking started a new map after a loss: the Atlas gets a new map for it.
    if (kf.map_index != current_map_index) {
      current_map = atlas.createMap();
      current_map_index = kf.map_index;
    }
    const std::atomic<bool>* abort = options.sequential ? nullptr : &new_keyframe;
    Result<MapUpdate> u = mapper.insertKeyframe(kf, current_map, abort);
    if (!u) {
      LOG_WARN << "local mapping: keyframe " << kf.index << " rejected: " << u.message();
      return std::nullopt;
    }
    keyframes_mapped.fetch_add(1, std::memory_order_relaxed);
    if (job->objects) mapObjects(kf, *job->objects, abort);
    return std::make_shared<const MapUpdate>(std::move(u.value()));
  }

  // Each object seen in the keyframe gets it in its own Atlas map (label = its id), in the
  // object's frame: the keyframe pose is T_object_camera, its points are the features
  // labelled with the object; the mapper's local BA then runs on that map's window.
  void mapObjects(const TrackedFrame& kf, const ObjectFrameResult& objects, const std::atomic<bool>* abort) {
    for (const ObjectObservation& o : objects.objects) {
      if (o.predicted) continue;  // no features of it in this keyframe
      auto [it, fresh] = object_maps.emplace(o.id, MapId());
      if (fresh) it->second = atlas.createMap(o.id);
      TrackedFrame in_object = kf;
      in_object.T_world_camera = o.T_camera_object.inverse();
      Result<MapUpdate> u = mapper.insertKeyframe(in_object, it->second, abort);
      if (!u) {
        LOG_WARN << "local mapping: keyframe " << kf.index << " of object " << o.id << " rejected: " << u.message();
        continue;
      }
      object_keyframes_mapped.fetch_add(1, std::memory_order_relaxed);
    }
  }

  std::optional<int> write(FrameMsg&& m) {
    bool estimated = false;
    SE3 T = SE3::Identity();
    if (m.frame) {
      const TrackingState s = m.frame->state;
      estimated = s != TrackingState::kLost;
      if (s == TrackingState::kLost) {
        ++frames_lost;
        if (!was_lost) ++losses;
      }
      was_lost = s == TrackingState::kLost;
      T = m.frame->T_world_camera;
      maps.store(static_cast<std::uint64_t>(m.frame->map_index) + 1, std::memory_order_relaxed);
    }
    auto orThrow = [](const Status& st) {
      if (!st) throw std::runtime_error(st.message());
    };
    if (writer) orThrow(writer->writeCameraPose(m.index, m.timestamp, T, estimated));
    if (writer && params.feature_labels && m.objects && m.frame) {
      std::vector<LabelledFeature> labelled;
      labelled.reserve(m.frame->features.size());
      for (const Feature& f : m.frame->features)
        labelled.push_back({f.track_id, f.kp.pt.x, f.kp.pt.y, f.u_right >= 0 ? f.kp.pt.x - f.u_right : -1.0f, f.label});
      orThrow(writer->writeFeatureLabels(m.index, labelled));
    }
    recent_times[m.index] = m.timestamp;
    while (recent_times.size() > 64) recent_times.erase(recent_times.begin());
    if (m.objects && estimated) {
      for (const auto& o : m.objects->objects) {
        // poses of the frames before a new object was confirmed (or since a re-found one was
        // last seen) come first
        for (const auto& [idx, T_e] : o.earlier) {
          const auto t = recent_times.find(idx);
          if (writer && t != recent_times.end()) orThrow(writer->writeObjectPose(o.id, t->second, T_e));
        }
        if (writer) orThrow(writer->writeObjectPose(o.id, m.timestamp, o.T_world_object));
        object_ids.insert(o.id);
      }
      n_objects.store(object_ids.size(), std::memory_order_relaxed);
    }
    if (options.on_pose) options.on_pose(m.index, m.timestamp, estimated);
    written.fetch_add(1, std::memory_order_relaxed);
    if (!m.skipped) processed.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }

  // Writes the dense maps once every stage has ended.
  Status saveMaps() {
    if (!dense_stage) return Status::Ok();
    try {
      dense_stage->saveMaps();
    } catch (const std::exception& e) {
      return Error{e.what()};
    }
    return Status::Ok();
  }

  StereoRig rig;
  SystemParams params;
  SystemOptions options;
  RunWriter* writer;
  Profiler* profiler;
  Tracker tracker;
  Atlas atlas;
  LocalMapper mapper;
  MotionSegmenter segmenter;
  ObjectTracker object_tracker;
  std::unique_ptr<DenseStage> dense_stage;

  std::shared_ptr<Queue<InputFrame>> input;
  std::shared_ptr<Queue<FrameMsg>> tracked, to_dense, to_sink;
  std::shared_ptr<Queue<LabelsMsg>> labels_feedback;
  std::optional<std::uint64_t> labels_index;  // the frame of the labels applied last (tracking thread)
  std::optional<std::uint64_t> last_sent;     // the last frame tracking sent on (tracking thread)
  std::shared_ptr<Queue<KeyframeMsg>> keyframes;
  std::shared_ptr<Queue<MapUpdateMsg>> map_updates;
  std::unique_ptr<PipelineModule<InputFrame, FrameMsg>> tracking;
  std::unique_ptr<PipelineModule<FrameMsg, FrameMsg>> segmentation;
  std::unique_ptr<PipelineModule<KeyframeMsg, MapUpdateMsg>> mapping;
  std::unique_ptr<PipelineModule<FrameMsg, int>> dense, sink;
  ModuleList modules;

  std::atomic<bool> new_keyframe{false};
  long long last_mapped = -1;  // frame index of the last keyframe sent to mapping
  MapId current_map = Atlas::kWorldMap;  // local-mapping thread
  std::map<int, MapId> object_maps;      // object id -> its Atlas map (local-mapping thread)
  int current_map_index = 0;
  std::set<int> object_ids;    // output thread
  std::map<std::uint64_t, double> recent_times;  // output thread: frame index -> timestamp (recent)
  bool started = false, finished = false, was_lost = false, maps_saved = false;
  Status init_error = Status::Ok();  // a stage that could not be set up (start() reports it)
  std::atomic<std::uint64_t> written{0}, processed{0}, frames_lost{0}, losses{0}, keyframes_mapped{0}, n_objects{0}, maps{1},
      object_keyframes_mapped{0};
};

System::System(const StereoRig& rig, SystemParams params, SystemOptions options, RunWriter* writer,
               Profiler* profiler)
    : impl_(std::make_unique<Impl>(rig, std::move(params), options, writer, profiler)) {}

System::~System() { stop(); }

Status System::start() {
  if (impl_->started) return Error{"System::start called twice"};
  if (!impl_->init_error) return impl_->init_error;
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
  Status st = impl_->options.sequential ? runSequential(impl_->modules) : joinAll(impl_->modules);
  Status maps = impl_->saveMaps();
  impl_->maps_saved = true;
  return st ? maps : st;
}

void System::stop() {
  if (!impl_ || !impl_->started) return;
  impl_->finished = true;
  impl_->input->close();
  stopAll(impl_->modules);
  if (!impl_->maps_saved) {
    impl_->maps_saved = true;
    Status s = impl_->saveMaps();
    if (!s) {
      LOG_ERROR << s.message();
    }
  }
}

RunSummary System::summary() const {
  RunSummary s;
  s.frames_processed = impl_->processed.load();
  s.frames_dropped = impl_->input->dropped();
  s.dense_frames_dropped = impl_->to_dense ? impl_->to_dense->dropped() : 0;
  s.tracking_losses = impl_->losses.load();
  s.frames_lost = impl_->frames_lost.load();
  s.objects = impl_->n_objects.load();
  s.maps = impl_->maps.load();
  s.mode = impl_->options.sequential ? "sequential" : "threaded";
  return s;
}

std::uint64_t System::framesWritten() const { return impl_->written.load(); }
std::uint64_t System::keyframesMapped() const { return impl_->keyframes_mapped.load(); }
std::uint64_t System::objectsFound() const { return impl_->n_objects.load(); }
std::uint64_t System::objectKeyframesMapped() const { return impl_->object_keyframes_mapped.load(); }

}  // namespace dymslam
