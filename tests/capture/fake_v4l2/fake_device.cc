// The emulated UVC ZED: formats, frame rates, mmap buffers, the real-time sensor thread.
#include "fake_device.h"

#include <fcntl.h>

#include <cstdio>

namespace fake_v4l2 {

std::mutex g_mutex;
std::condition_variable g_frame_ready;
std::map<int, std::unique_ptr<Dev>>* g_devs = nullptr;
std::map<void*, size_t>* g_mappings = nullptr;

namespace {

long envLong(const char* name, long def) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : def;
}
std::string envStr(const char* name, const char* def) {
  const char* v = std::getenv(name);
  return v && *v ? v : def;
}
std::string devicePath() { return envStr("FAKE_V4L2_DEVICE", "/dev/video42"); }

std::vector<int> ratesFor(int w, int h) {
  if (w == 1344 && h == 376) return {15, 30, 60, 100};
  if (w == 2560 && h == 720) return {15, 30, 60};
  if (w == 3840 && h == 1080) return {15, 30};
  if (w == 4416 && h == 1242) return {15};
  return {30};
}


size_t pageAlign(size_t n) {
  const size_t p = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  return (n + p - 1) / p * p;
}

}  // namespace

Dev* find(int fd) {
  if (!g_devs) return nullptr;
  auto it = g_devs->find(fd);
  return it == g_devs->end() ? nullptr : it->second.get();
}


void freeBuffers(Dev& d) {
  for (Buf& b : d.bufs) {
    if (b.mem && !b.mapped) {
      real<MunmapFn>("munmap")(b.mem, b.len);
      g_mappings->erase(b.mem);
    }
  }
  d.bufs.clear();
  d.queued.clear();
  d.done.clear();
}

// The sensor thread of one streaming device: frame k is rendered ahead of
// time, then at STREAMON + (k+1)/fps copied into the oldest queued buffer
// (none queued: the frame is dropped, as a UVC driver does).
void produce(Dev* d) {
  std::unique_lock<std::mutex> lock(g_mutex);
  const int w = d->fmt.w, h = d->fmt.h, fps = d->fps;
  const double t_on = d->t_on;
  const std::uint64_t limit = d->limit;
  const long eio_every = d->eio_every, stall_every = d->stall_every;
  const double stall_s = d->stall_ms / 1000.0;
  double stalled = 0;  // the schedule's delay so far (stalls)
  std::shared_ptr<fake_v4l2::FrameSource> source = d->source;
  lock.unlock();
  const size_t stride = static_cast<size_t>(w) * 2, bytes = stride * h;
  const size_t n = source->size();
  std::map<std::uint64_t, std::vector<std::uint8_t>> cache;  // sequence frames rendered so far
  std::vector<std::uint8_t> staging(bytes);
  for (std::uint64_t k = 0; k < limit && d->run.load(); ++k) {
    const bool error = eio_every > 0 && (k + 1) % static_cast<std::uint64_t>(eio_every) == 0;
    const std::vector<std::uint8_t>* img = &staging;
    if (!error) {
      if (n > 0 && n * bytes <= (size_t(1) << 30)) {
        auto it = cache.find(k % n);
        if (it == cache.end()) {
          it = cache.emplace(k % n, std::vector<std::uint8_t>(bytes)).first;
          source->render(k, w, h, stride, it->second.data());
        }
        img = &it->second;
      } else {
        source->render(k, w, h, stride, staging.data());
      }
    }
    if (stall_every > 0 && (k + 1) % static_cast<std::uint64_t>(stall_every) == 0) stalled += stall_s;
    const double due = t_on + stalled + double(k + 1) / fps;
    for (double t = now(); t < due && d->run.load(); t = now())
      ::usleep(static_cast<useconds_t>(std::min(due - t, 0.02) * 1e6) + 1);
    lock.lock();
    if (!d->run.load() || d->gone || !d->streaming) break;
    d->next_k = k + 1;
    if (!d->queued.empty()) {
      const int i = d->queued.front();
      d->queued.pop_front();
      Buf& b = d->bufs[i];
      b.queued = false;
      b.done = true;
      b.sequence = static_cast<std::uint32_t>(k);
      b.ts = due;
      b.flags = error ? V4L2_BUF_FLAG_ERROR : 0;
      b.bytesused = error ? 0 : static_cast<std::uint32_t>(bytes);
      if (!error) std::memcpy(b.mem, img->data(), bytes);
      d->done.push_back(i);
      g_frame_ready.notify_all();
    }
    lock.unlock();
  }
}

// Stops the sensor thread; called with `lock` held on g_mutex (released while joining).
void stopProducer(Dev& d, std::unique_lock<std::mutex>& lock) {
  d.run = false;
  if (d.producer.joinable()) {
    std::thread t = std::move(d.producer);
    lock.unlock();
    t.join();
    lock.lock();
  }
}

int openFake(const char* path, int flags) {
  const std::string p = devicePath();
  if (!path || p != path) return -2;
  auto dev = std::make_unique<Dev>();
  Dev& d = *dev;
  d.nonblock = (flags & O_NONBLOCK) != 0;
  const std::string formats = envStr("FAKE_V4L2_FORMATS", "1344x376,2560x720,3840x1080,4416x1242");
  size_t pos = 0;
  while (pos < formats.size()) {
    size_t end = formats.find(',', pos);
    if (end == std::string::npos) end = formats.size();
    int w = 0, h = 0;
    if (std::sscanf(formats.substr(pos, end - pos).c_str(), "%dx%d", &w, &h) == 2 && w > 0 && h > 0)
      d.sizes.push_back({w, h});
    pos = end + 1;
  }
  if (d.sizes.empty()) d.sizes.push_back({1344, 376});
  d.fmt = d.sizes.front();
  d.fps = ratesFor(d.fmt.w, d.fmt.h).front();
  d.source = std::make_shared<fake_v4l2::FrameSource>(envStr("FAKE_V4L2_SEQUENCE", ""));
  if (!d.source->ok()) {
    errno = EIO;
    return -1;
  }
  d.unplug_after = envLong("FAKE_V4L2_UNPLUG_AFTER", -1);
  d.eio_every = envLong("FAKE_V4L2_EIO_EVERY", 0);
  d.stall_every = envLong("FAKE_V4L2_STALL_EVERY", 0);  // every N frames the sensor stalls ...
  d.stall_ms = envLong("FAKE_V4L2_STALL_MS", 0);        // ... for this long

  if (d.source->size() > 0 && envLong("FAKE_V4L2_LOOP", 0) == 0) d.limit = d.source->size();
  const long max_frames = envLong("FAKE_V4L2_MAX_FRAMES", 0);
  if (max_frames > 0) d.limit = std::min<std::uint64_t>(d.limit, static_cast<std::uint64_t>(max_frames));
  const int fd = real<OpenFn>("open")("/dev/null", O_RDWR | O_CLOEXEC);
  if (fd < 0) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_devs) g_devs = new std::map<int, std::unique_ptr<Dev>>();
  if (!g_mappings) g_mappings = new std::map<void*, size_t>();
  (*g_devs)[fd] = std::move(dev);
  return fd;
}

void fillBuffer(const Dev& d, int i, v4l2_buffer* b) {
  const Buf& x = d.bufs[i];
  b->index = static_cast<std::uint32_t>(i);
  b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b->memory = V4L2_MEMORY_MMAP;
  b->length = static_cast<std::uint32_t>(x.len);
  b->m.offset = static_cast<std::uint32_t>(i * x.len);
  b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | (x.mapped ? V4L2_BUF_FLAG_MAPPED : 0) |
             (x.queued ? V4L2_BUF_FLAG_QUEUED : 0) | (x.done ? V4L2_BUF_FLAG_DONE : 0);
  b->field = V4L2_FIELD_NONE;
}

int fakeIoctl(Dev& d, unsigned long req, void* arg, std::unique_lock<std::mutex>& lock) {
  if (d.gone) return ENODEV;
  switch (req) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      std::memset(c, 0, sizeof(*c));
      std::strcpy(reinterpret_cast<char*>(c->driver), "uvcvideo");
      std::strcpy(reinterpret_cast<char*>(c->card), "ZED (fake V4L2)");
      std::strcpy(reinterpret_cast<char*>(c->bus_info), "usb-fake-1");
      c->version = 0x060100;
      c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* f = static_cast<v4l2_fmtdesc*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || f->index != 0) return EINVAL;
      f->pixelformat = V4L2_PIX_FMT_YUYV;
      f->flags = 0;
      std::strcpy(reinterpret_cast<char*>(f->description), "YUYV 4:2:2");
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* f = static_cast<v4l2_frmsizeenum*>(arg);
      if (f->pixel_format != V4L2_PIX_FMT_YUYV || f->index >= d.sizes.size()) return EINVAL;
      f->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      f->discrete.width = static_cast<std::uint32_t>(d.sizes[f->index].w);
      f->discrete.height = static_cast<std::uint32_t>(d.sizes[f->index].h);
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* f = static_cast<v4l2_frmivalenum*>(arg);
      bool offered = false;
      for (const Size& s : d.sizes) offered |= s.w == int(f->width) && s.h == int(f->height);
      const std::vector<int> rates = ratesFor(int(f->width), int(f->height));
      if (f->pixel_format != V4L2_PIX_FMT_YUYV || !offered || f->index >= rates.size()) return EINVAL;
      f->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      f->discrete.numerator = 1;
      f->discrete.denominator = static_cast<std::uint32_t>(rates[rates.size() - 1 - f->index]);
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      Size s = d.fmt;
      if (req != VIDIOC_G_FMT) {
        if (req == VIDIOC_S_FMT && (d.streaming || !d.bufs.empty())) return EBUSY;
        // Like a UVC driver: the nearest offered size, YUYV whatever was asked.
        long best = -1;
        for (const Size& c : d.sizes) {
          const long diff = std::labs(long(c.w) * c.h - long(f->fmt.pix.width) * f->fmt.pix.height) +
                            std::labs(long(c.w) - long(f->fmt.pix.width));
          if (best < 0 || diff < best) {
            best = diff;
            s = c;
          }
        }
        if (req == VIDIOC_S_FMT) {
          d.fmt = s;
          const std::vector<int> rates = ratesFor(s.w, s.h);
          if (std::find(rates.begin(), rates.end(), d.fps) == rates.end()) d.fps = rates.front();
        }
      }
      f->fmt.pix.width = static_cast<std::uint32_t>(s.w);
      f->fmt.pix.height = static_cast<std::uint32_t>(s.h);
      f->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
      f->fmt.pix.field = V4L2_FIELD_NONE;
      f->fmt.pix.bytesperline = static_cast<std::uint32_t>(s.w * 2);
      f->fmt.pix.sizeimage = static_cast<std::uint32_t>(s.w * 2 * s.h);
      f->fmt.pix.colorspace = V4L2_COLORSPACE_SRGB;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      if (req == VIDIOC_S_PARM) {
        if (d.streaming) return EBUSY;
        const auto& tpf = p->parm.capture.timeperframe;
        const double want = tpf.numerator ? double(tpf.denominator) / tpf.numerator : d.fps;
        const std::vector<int> rates = ratesFor(d.fmt.w, d.fmt.h);
        int best = rates.front();
        for (int r : rates)
          if (std::fabs(r - want) < std::fabs(best - want)) best = r;
        d.fps = best;
      }
      std::memset(&p->parm, 0, sizeof(p->parm));
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe.numerator = 1;
      p->parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(d.fps);
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) return EINVAL;
      if (d.streaming) return EBUSY;
      stopProducer(d, lock);
      freeBuffers(d);
      if (r->count == 0) return 0;
      r->count = std::min<std::uint32_t>(std::max<std::uint32_t>(r->count, 2), 16);
      const size_t len = pageAlign(static_cast<size_t>(d.fmt.w) * 2 * d.fmt.h);
      for (std::uint32_t i = 0; i < r->count; ++i) {
        void* m = real<MmapFn>("mmap")(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED) return ENOMEM;
        (*g_mappings)[m] = len;
        Buf b;
        b.mem = m;
        b.len = len;
        d.bufs.push_back(b);
      }
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= d.bufs.size()) return EINVAL;
      fillBuffer(d, int(b->index), b);
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= d.bufs.size() || b->memory != V4L2_MEMORY_MMAP) return EINVAL;
      Buf& x = d.bufs[b->index];
      if (x.queued || x.done) return EINVAL;
      x.queued = true;
      d.queued.push_back(int(b->index));
      fillBuffer(d, int(b->index), b);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!d.streaming) return EINVAL;
      if (d.done.empty()) return EAGAIN;  // (blocking mode is handled by the caller)
      const int i = d.done.front();
      d.done.pop_front();
      Buf& x = d.bufs[i];
      x.done = false;
      fillBuffer(d, i, b);
      b->flags |= x.flags;
      b->bytesused = x.bytesused;
      b->sequence = x.sequence;
      b->timestamp.tv_sec = static_cast<time_t>(std::floor(x.ts));
      b->timestamp.tv_usec = static_cast<suseconds_t>((x.ts - std::floor(x.ts)) * 1e6);
      ++d.dequeued;
      if (d.unplug_after >= 0 && d.dequeued >= static_cast<std::uint64_t>(d.unplug_after)) {
        d.gone = true;  // the device vanishes: the sensor stops, every later call fails
        d.run = false;
        g_frame_ready.notify_all();
      }
      return 0;
    }
    case VIDIOC_STREAMON:
      if (d.bufs.empty()) return EINVAL;
      if (!d.streaming) {
        d.streaming = true;
        d.t_on = now();
        d.next_k = 0;
        d.run = true;
        d.producer = std::thread(produce, &d);
      }
      return 0;
    case VIDIOC_STREAMOFF:
      d.streaming = false;
      stopProducer(d, lock);
      for (Buf& x : d.bufs) x.queued = x.done = false;
      d.queued.clear();
      d.done.clear();
      return 0;
    default:
      return ENOTTY;
  }
}

// Readiness of a fake device for poll/select (with the mutex held).
short fakeRevents(Dev& d, short events) {
  if (d.gone) return POLLERR | POLLHUP;
  if (!d.streaming) return POLLERR;
  return d.done.empty() ? 0 : short(events & (POLLIN | POLLRDNORM));
}

}  // namespace fake_v4l2
