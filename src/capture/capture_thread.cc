#include "dymslam/capture/capture_thread.h"

#include <chrono>

#include "dymslam/capture/zed_modes.h"
#include "dymslam/core/logging.h"

namespace dymslam {

CaptureThread::CaptureThread(std::unique_ptr<V4l2Camera> camera, StereoRectifier rectifier,
                             std::shared_ptr<SpscQueue<StereoFrame>> output, CaptureOptions options,
                             Profiler* profiler)
    : camera_(std::move(camera)),
      rectifier_(std::move(rectifier)),
      output_(std::move(output)),
      options_(options),
      profiler_(profiler) {}

CaptureThread::~CaptureThread() {
  stop();
  if (thread_.joinable()) thread_.join();
}

Status CaptureThread::start() {
  if (thread_.joinable() || ended()) return Error{"CaptureThread::start called twice"};
  if (!camera_ || !output_) return Error{"CaptureThread: no camera or no output queue"};
  const cv::Size eye(camera_->width() / 2, camera_->height());
  if (rectifier_.inputSize() != eye) {
    return Error{"camera " + camera_->config().device + " delivers " + std::to_string(eye.width) + "x" +
                 std::to_string(eye.height) + " per eye but the calibration is for " +
                 std::to_string(rectifier_.inputSize().width) + "x" + std::to_string(rectifier_.inputSize().height)};
  }
  Status st = camera_->start();
  if (!st) return st;
  thread_ = std::thread([this] {
    // An exception (cv::Exception from the conversion or the rectification) must not escape
    // the thread (std::terminate in the middle of a live run): it ends the capture as an error.
    try {
      run();
    } catch (const std::exception& e) {
      finish(Status(Error{std::string("capture: ") + e.what()}), std::string("exception: ") + e.what());
    } catch (...) {
      finish(Status(Error{"capture: unknown exception"}), "exception");
    }
  });
  return Status::Ok();
}

void CaptureThread::stop() { stop_.store(true, std::memory_order_release); }

Status CaptureThread::join() {
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

CaptureStats CaptureThread::stats() const {
  CaptureStats s;
  s.delivered = delivered_.load(std::memory_order_relaxed);
  s.pushed = pushed_.load(std::memory_order_relaxed);
  s.dropped = output_ ? output_->dropped() : 0;
  s.sequence_gaps = gaps_.load(std::memory_order_relaxed);
  s.error_frames = errors_.load(std::memory_order_relaxed);
  std::lock_guard<std::mutex> lock(mutex_);
  s.first_timestamp = first_ts_;
  s.last_timestamp = last_ts_;
  return s;
}

std::string CaptureThread::endReason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reason_;
}

void CaptureThread::finish(Status status, const std::string& reason) {
  camera_->stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::move(status);
    reason_ = reason;
  }
  output_->close();
  ended_.store(true, std::memory_order_release);
}

void CaptureThread::run() {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto last_frame = t0;
  for (;;) {
    if (stop_.load(std::memory_order_acquire)) return finish(Status::Ok(), "stopped");
    if (output_->closed()) return finish(Status::Ok(), "queue closed");
    if (options_.max_frames > 0 && delivered_.load() + gaps_.load() >= options_.max_frames)
      return finish(Status::Ok(), "frame limit");
    const auto now = Clock::now();
    if (options_.max_duration_s > 0 && std::chrono::duration<double>(now - t0).count() >= options_.max_duration_s)
      return finish(Status::Ok(), "duration");

    StereoFrame frame;
    Status convert_status;
    auto got = camera_->grab(
        [&](const RawFrame& raw) {
          ScopedTimer timer(profiler_, "capture.convert");
          // A view over the mmap buffer; the conversion copies out of it before the buffer is re-queued.
          const cv::Mat yuyv(raw.height, raw.width, CV_8UC2, const_cast<std::uint8_t*>(raw.data), raw.stride);
          convert_status = yuyvSideBySideToBgr(yuyv, frame.left, frame.right);
          frame.index = raw.sequence;
          frame.timestamp = raw.timestamp;
        },
        options_.poll_timeout_ms);
    const CameraCounters& c = camera_->counters();
    gaps_.store(c.sequence_gaps, std::memory_order_relaxed);
    errors_.store(c.error_frames + c.short_frames, std::memory_order_relaxed);
    if (!got) return finish(Status(Error{got.message()}), got.message());
    if (!*got) {
      const double idle = std::chrono::duration<double>(Clock::now() - last_frame).count();
      if (options_.stall_timeout_s > 0 && idle >= options_.stall_timeout_s) {
        const std::string msg = "camera " + camera_->config().device + ": no frame for " +
                                std::to_string(static_cast<int>(idle * 1000)) + " ms after " +
                                std::to_string(c.delivered) + " frames (device stalled)";
        return finish(Status(Error{msg}), msg);
      }
      continue;
    }
    last_frame = Clock::now();
    delivered_.store(c.delivered, std::memory_order_relaxed);
    if (!convert_status) return finish(convert_status, convert_status.message());
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (first_ts_ == 0) first_ts_ = frame.timestamp;
      last_ts_ = frame.timestamp;
    }
    if (!rectifier_.identity()) {
      ScopedTimer timer(profiler_, "capture.rectify");
      cv::Mat l, r;
      rectifier_.rectify(frame.left, frame.right, l, r);
      frame.left = l;
      frame.right = r;
    }
    if (!output_->push(std::move(frame))) return finish(Status::Ok(), "queue closed");
    pushed_.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace dymslam
