#include "dymslam/capture/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <thread>

#include "dymslam/capture/zed_modes.h"
#include "dymslam/core/logging.h"

namespace dymslam {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::string errnoText(int err) {
  const char* name = err == ENODEV   ? "ENODEV"
                     : err == ENXIO  ? "ENXIO"
                     : err == EIO    ? "EIO"
                     : err == EBUSY  ? "EBUSY"
                     : err == EINVAL ? "EINVAL"
                     : err == ENOENT ? "ENOENT"
                     : err == EACCES ? "EACCES"
                     : err == ENOTTY ? "ENOTTY"
                                     : nullptr;
  std::string s = std::strerror(err);
  return name ? std::string(name) + ": " + s : s;
}

bool isGone(int err) { return err == ENODEV || err == ENXIO; }

double monotonicNow() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

std::string offeredSizes(int fd, std::uint32_t pixfmt) {
  std::ostringstream os;
  v4l2_frmsizeenum fs{};
  fs.pixel_format = pixfmt;
  for (fs.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) == 0; ++fs.index) {
    if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE)
      os << (fs.index ? ", " : "") << fs.discrete.width << "x" << fs.discrete.height;
    else
      os << (fs.index ? ", " : "") << fs.stepwise.min_width << "x" << fs.stepwise.min_height << ".."
         << fs.stepwise.max_width << "x" << fs.stepwise.max_height;
    if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
  }
  const std::string s = os.str();
  return s.empty() ? "none listed" : s;
}

}  // namespace

Error V4l2Camera::fail(const std::string& what, int err) {
  if (isGone(err)) disconnected_ = true;
  return Error{"camera " + config_.device + ": " + what + " (" + errnoText(err) + ")"};
}

Result<std::unique_ptr<V4l2Camera>> V4l2Camera::open(const CameraConfig& config) {
  std::unique_ptr<V4l2Camera> cam(new V4l2Camera());
  cam->config_ = config;
  if (config.width <= 0 || config.height <= 0 || config.fps <= 0 || config.buffers < 2)
    return Error{"camera " + config.device + ": bad configuration (size " + std::to_string(config.width) +
                 "x" + std::to_string(config.height) + ", " + std::to_string(config.fps) + " fps, " +
                 std::to_string(config.buffers) + " buffers; need positive values and >= 2 buffers)"};
  for (int attempt = 0;; ++attempt) {
    cam->fd_ = ::open(config.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (cam->fd_ >= 0) break;
    const int err = errno;
    if (err == EBUSY && attempt < config.busy_retries) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (err == ENOENT)
      return Error{"camera " + config.device + ": no such device (is the camera plugged in? see --list)"};
    return cam->fail("cannot open", err);
  }
  Status st = cam->configure();
  if (!st) return Error{st.message()};
  return cam;
}

Status V4l2Camera::configure() {
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
    const int err = errno;
    if (err == ENOTTY || err == EINVAL) return Error{"camera " + config_.device + ": not a V4L2 device"};
    return fail("VIDIOC_QUERYCAP failed", err);
  }
  card_ = reinterpret_cast<const char*>(cap.card);
  driver_ = reinterpret_cast<const char*>(cap.driver);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
    return Error{"camera " + config_.device + " ('" + card_ + "'): not a video capture device"};
  if (!(caps & V4L2_CAP_STREAMING))
    return Error{"camera " + config_.device + " ('" + card_ + "'): does not support streaming I/O"};

  // Format: the driver may adjust what we ask for, so check what it returns.
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.height);
  fmt.fmt.pix.pixelformat = config_.pixel_format;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  int r = -1;
  for (int attempt = 0;; ++attempt) {
    r = xioctl(fd_, VIDIOC_S_FMT, &fmt);
    if (r == 0 || errno != EBUSY || attempt >= config_.busy_retries) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string wanted = std::to_string(config_.width) + "x" + std::to_string(config_.height) + " " +
                             fourccToString(config_.pixel_format);
  if (r != 0) {
    const int err = errno;
    if (err == EBUSY) return fail("format " + wanted + " refused: the device is busy (in use by another program?)", err);
    return fail("format " + wanted + " refused (offers " + offeredSizes(fd_, config_.pixel_format) + ")", err);
  }
  if (fmt.fmt.pix.pixelformat != config_.pixel_format || static_cast<int>(fmt.fmt.pix.width) != config_.width ||
      static_cast<int>(fmt.fmt.pix.height) != config_.height) {
    return Error{"camera " + config_.device + " ('" + card_ + "') refused " + wanted + ": the driver chose " +
                 std::to_string(fmt.fmt.pix.width) + "x" + std::to_string(fmt.fmt.pix.height) + " " +
                 fourccToString(fmt.fmt.pix.pixelformat) + " (it offers " +
                 fourccToString(config_.pixel_format) + " at " + offeredSizes(fd_, config_.pixel_format) + ")"};
  }
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  const std::size_t min_stride = static_cast<std::size_t>(width_) * 2;
  stride_ = std::max<std::size_t>(fmt.fmt.pix.bytesperline, min_stride);
  size_image_ = std::max<std::size_t>(fmt.fmt.pix.sizeimage, stride_ * height_);

  // Frame rate.
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config_.fps);
  if (xioctl(fd_, VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0) {
    fps_ = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
           parm.parm.capture.timeperframe.numerator;
    if (std::abs(fps_ - config_.fps) > 0.01 * config_.fps) {
      LOG_WARN << "camera " << config_.device << ": asked for " << config_.fps << " fps, the driver set " << fps_;
    }
  } else {
    if (isGone(errno)) return fail("VIDIOC_S_PARM failed", errno);
    fps_ = config_.fps;
    LOG_WARN << "camera " << config_.device << ": cannot set the frame rate (VIDIOC_S_PARM: "
             << std::strerror(errno) << "); assuming " << fps_ << " fps";
  }

  // Buffers.
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) {
    const int err = errno;
    if (err == EINVAL) return Error{"camera " + config_.device + ": does not support mmap streaming"};
    return fail("VIDIOC_REQBUFS failed", err);
  }
  if (req.count < 2)
    return Error{"camera " + config_.device + ": the driver granted only " + std::to_string(req.count) +
                 " buffer(s); need at least 2"};
  buffers_.resize(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) != 0) return fail("VIDIOC_QUERYBUF failed", errno);
    void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) return fail("mmap of buffer " + std::to_string(i) + " failed", errno);
    buffers_[i].start = p;
    buffers_[i].length = buf.length;
  }
  LOG_INFO << "camera " << config_.device << " ('" << card_ << "', " << driver_ << "): " << width_ << "x"
           << height_ << " " << fourccToString(config_.pixel_format) << " @ " << fps_ << " fps, "
           << buffers_.size() << " mmap buffers";
  return Status::Ok();
}

V4l2Camera::~V4l2Camera() {
  stop();
  for (Buffer& b : buffers_)
    if (b.start) ::munmap(b.start, b.length);
  buffers_.clear();
  if (fd_ >= 0) ::close(fd_);
}

Status V4l2Camera::start() {
  if (streaming_) return Status::Ok();
  if (disconnected_) return Error{"camera " + config_.device + ": disconnected"};
  for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) return fail("VIDIOC_QBUF failed", errno);
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  int r = -1;
  for (int attempt = 0;; ++attempt) {
    r = xioctl(fd_, VIDIOC_STREAMON, &type);
    if (r == 0 || errno != EBUSY || attempt >= config_.busy_retries) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (r != 0) return fail("VIDIOC_STREAMON failed", errno);
  streaming_ = true;
  have_sequence_ = false;
  return Status::Ok();
}

void V4l2Camera::stop() {
  if (!streaming_) return;
  streaming_ = false;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMOFF, &type) != 0 && !disconnected_) {
    LOG_WARN << "camera " << config_.device << ": VIDIOC_STREAMOFF failed: " << std::strerror(errno);
  }
}

Result<bool> V4l2Camera::grab(const FrameCallback& fn, int timeout_ms) {
  if (!pending_error_.empty()) return Error{pending_error_};
  if (disconnected_) return Error{"camera " + config_.device + ": disconnected"};
  if (!streaming_) return Error{"camera " + config_.device + ": grab() before start()"};
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(0, timeout_ms));
  for (;;) {
    const int left_ms = static_cast<int>(
        std::max<long long>(0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count()));
    pollfd p{fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, left_ms);
    if (pr < 0) {
      if (errno == EINTR) {
        if (Clock::now() >= deadline) break;
        continue;
      }
      return fail("poll failed", errno);
    }
    if (pr == 0) break;  // timeout
    if (p.revents & POLLNVAL) return Error{"camera " + config_.device + ": poll: file descriptor not open"};

    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
      const int err = errno;
      if (isGone(err)) {
        return fail("disconnected after " + std::to_string(counters_.delivered) + " frames", err);
      }
      if (p.revents & (POLLERR | POLLHUP)) {
        disconnected_ = (p.revents & POLLHUP) != 0;
        return Error{"camera " + config_.device + ": " +
                     (disconnected_ ? "disconnected (POLLHUP)" : "device error (POLLERR)") + " after " +
                     std::to_string(counters_.delivered) + " frames"};
      }
      if (err == EAGAIN || err == EBUSY) {  // spurious wake-up: wait again
        if (Clock::now() >= deadline) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      if (err == EIO) {  // transient (e.g. signal loss): give the buffer back if we got one
        ++counters_.error_frames;
        if (buf.index < buffers_.size()) xioctl(fd_, VIDIOC_QBUF, &buf);
        return false;
      }
      return fail("VIDIOC_DQBUF failed", err);
    }
    if (buf.index >= buffers_.size())
      return Error{"camera " + config_.device + ": driver returned unknown buffer " + std::to_string(buf.index)};

    const std::size_t need = static_cast<std::size_t>(width_) * 2 * height_;
    bool usable = true;
    if (buf.flags & V4L2_BUF_FLAG_ERROR) {
      ++counters_.error_frames;
      usable = false;
    } else if (buf.bytesused < need && buf.bytesused != 0) {
      ++counters_.short_frames;
      usable = false;
    }
    if (have_sequence_ && buf.sequence > last_sequence_ + 1) counters_.sequence_gaps += buf.sequence - last_sequence_ - 1;
    have_sequence_ = true;
    last_sequence_ = buf.sequence;

    if (usable) {
      RawFrame f;
      f.data = static_cast<const std::uint8_t*>(buffers_[buf.index].start);
      f.bytes_used = buf.bytesused ? buf.bytesused : size_image_;
      f.width = width_;
      f.height = height_;
      f.stride = stride_;
      f.sequence = buf.sequence;
      const bool mono = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
                        (buf.timestamp.tv_sec != 0 || buf.timestamp.tv_usec != 0);
      f.monotonic = mono;
      f.timestamp = mono ? buf.timestamp.tv_sec + buf.timestamp.tv_usec * 1e-6 : monotonicNow();
      if (!mono && !warned_clock_) {
        warned_clock_ = true;
        LOG_WARN << "camera " << config_.device
                 << ": the driver gives no monotonic timestamps; using the dequeue time";
      }
      ++counters_.delivered;
      fn(f);
    }
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
      const int err = errno;
      Error e = fail(std::string(isGone(err) ? "disconnected" : "VIDIOC_QBUF failed") + " after " +
                         std::to_string(counters_.delivered) + " frames",
                     err);
      if (!usable) return e;
      pending_error_ = e.message;  // this frame was delivered: report the failure on the next call
    }
    return usable;
  }
  ++counters_.timeouts;
  return false;
}

}  // namespace dymslam
