// V4L2 capture of a UVC camera (kernel API, <linux/videodev2.h>): format and
// frame-rate negotiation, a ring of mmap buffers, kernel (monotonic)
// timestamps, and clear errors when the device is refused, stalls or vanishes.
//
//   CameraConfig cfg; cfg.device = "/dev/video0"; cfg.width = 1344; cfg.height = 376; cfg.fps = 30;
//   auto cam = V4l2Camera::open(cfg);          // QUERYCAP, S_FMT, S_PARM, REQBUFS, mmap
//   (*cam)->start();                           // QBUF all, STREAMON
//   auto got = (*cam)->grab([](const RawFrame& f) { ... }, 500);   // DQBUF, fn, QBUF
//   // got: true = a frame was handed to fn, false = none within the timeout, error = fatal
//
// Not thread-safe: one thread drives a camera. The destructor stops streaming,
// unmaps the buffers and closes the device.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dymslam/core/result.h"

namespace dymslam {

struct CameraConfig {
  std::string device = "/dev/video0";
  int width = 1344;   // full (side-by-side) frame
  int height = 376;
  int fps = 30;
  std::uint32_t pixel_format = 0x56595559;  // 'YUYV' (kFourccYUYV)
  int buffers = 4;                          // mmap buffers requested
  int busy_retries = 5;                     // EBUSY on open/S_FMT/STREAMON: retries (100 ms apart)
};

// One dequeued frame; `data` is valid only during the grab() callback.
struct RawFrame {
  const std::uint8_t* data = nullptr;
  std::size_t bytes_used = 0;
  int width = 0, height = 0;
  std::size_t stride = 0;      // bytes per row
  std::uint32_t sequence = 0;  // driver frame counter
  double timestamp = 0;        // seconds, CLOCK_MONOTONIC (kernel timestamp)
  bool monotonic = true;       // false: the driver gave no monotonic stamp; dequeue time used
};

struct CameraCounters {
  std::uint64_t delivered = 0;      // frames dequeued and handed to the callback
  std::uint64_t sequence_gaps = 0;  // frames the driver skipped (sequence jumps)
  std::uint64_t error_frames = 0;   // buffers returned with an error (EIO / FLAG_ERROR), re-queued
  std::uint64_t short_frames = 0;   // buffers with fewer bytes than a full frame, re-queued
  std::uint64_t timeouts = 0;       // grab() calls that saw no frame in time
};

class V4l2Camera {
 public:
  using FrameCallback = std::function<void(const RawFrame&)>;

  // Opens and configures the device (not streaming yet). Errors name the
  // device and the problem (missing, not a capture device, format refused...).
  static Result<std::unique_ptr<V4l2Camera>> open(const CameraConfig& config);
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  Status start();  // queues every buffer, STREAMON
  void stop();     // STREAMOFF (idempotent)
  bool streaming() const { return streaming_; }

  // Waits up to timeout_ms for a frame (poll; EINTR/EAGAIN retried), dequeues
  // it, calls fn, re-queues the buffer. true: fn was called; false: no frame
  // in time (or a bad buffer was skipped). Error: the device vanished
  // (ENODEV/ENXIO, POLLERR/POLLHUP) or failed otherwise; disconnected() tells.
  Result<bool> grab(const FrameCallback& fn, int timeout_ms);
  bool disconnected() const { return disconnected_; }

  const CameraConfig& config() const { return config_; }
  // What the driver agreed to.
  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  std::size_t stride() const { return stride_; }
  std::size_t bufferCount() const { return buffers_.size(); }
  const std::string& card() const { return card_; }
  const std::string& driver() const { return driver_; }
  const CameraCounters& counters() const { return counters_; }

 private:
  V4l2Camera() = default;
  Status configure();
  Error fail(const std::string& what, int err);

  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  CameraConfig config_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  bool disconnected_ = false;
  int width_ = 0, height_ = 0;
  std::size_t stride_ = 0, size_image_ = 0;
  double fps_ = 0;
  std::string card_, driver_;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  bool warned_clock_ = false;
  std::string pending_error_;  // a failure after a delivered frame, reported by the next grab()
  CameraCounters counters_;
};

// What a device offers (VIDIOC_ENUM_FMT / ENUM_FRAMESIZES / ENUM_FRAMEINTERVALS).
struct FrameSizeInfo {
  int width = 0, height = 0;  // stepwise/continuous ranges: the maximum size
  bool stepwise = false;
  int min_width = 0, min_height = 0;
  std::vector<double> fps;  // discrete frame intervals as frames/s (empty: unknown)
};
struct PixelFormatInfo {
  std::uint32_t fourcc = 0;
  std::string description;
  std::vector<FrameSizeInfo> sizes;
};
struct DeviceInfo {
  std::string path;
  std::string card, driver, bus;
  bool capture = false, streaming = false;
  std::string error;  // non-empty: the device could not be opened/queried
  std::vector<PixelFormatInfo> formats;
};

// Queries one device node.
DeviceInfo probeDevice(const std::string& path);
// Every video* node in `dir` (numeric order), probed.
std::vector<DeviceInfo> listDevices(const std::string& dir = "/dev");
// Human-readable description (one line per format/size; ZED modes marked).
std::string formatDeviceInfo(const DeviceInfo& info);

}  // namespace dymslam
