// libfake_v4l2.so: an LD_PRELOAD shim that emulates a ZED in UVC mode at one
// device path, so the real V4L2 capture code runs against it unchanged.
//
// Environment (read at each open of the device):
//   FAKE_V4L2_DEVICE        path of the emulated node (default /dev/video42)
//   FAKE_V4L2_SEQUENCE      KITTI-layout dir (image_2/image_3) served as side-by-side YUYV;
//                           unset: a synthetic pattern
//   FAKE_V4L2_FORMATS       offered YUYV sizes, e.g. "1344x376,2560x720" (default: the 4 ZED modes)
//   FAKE_V4L2_LOOP=1        loop the sequence (default: stall after its last frame)
//   FAKE_V4L2_MAX_FRAMES=N  produce at most N frames, then stall
//   FAKE_V4L2_UNPLUG_AFTER=N  after N dequeued frames the device vanishes (ENODEV, POLLERR|POLLHUP)
//   FAKE_V4L2_EIO_EVERY=N   every Nth frame comes back with V4L2_BUF_FLAG_ERROR
// Frames are produced in real time at the negotiated rate (frame k at
// STREAMON + (k+1)/fps, CLOCK_MONOTONIC, which is also its timestamp); a frame
// that finds no queued buffer is dropped like a UVC driver does (a sequence gap).
// v4l2_buffer.sequence = k, the served sequence frame is k (modulo its length with LOOP).
#include <dlfcn.h>
#include <fcntl.h>
#include <stdarg.h>

#include "fake_device.h"

using namespace fake_v4l2;

// The part every open variant shares: read the optional mode argument, then serve the
// fake device's path ourselves (openFake returns -2 for any other path).
#define FAKE_OPEN_PROLOGUE()                \
  mode_t mode = 0;                          \
  if (flags & (O_CREAT | O_TMPFILE)) {      \
    va_list ap;                             \
    va_start(ap, flags);                    \
    mode = va_arg(ap, mode_t);              \
    va_end(ap);                             \
  }                                         \
  if (const int fd = openFake(path, flags); fd != -2) return fd

extern "C" {

int open(const char* path, int flags, ...) {
  FAKE_OPEN_PROLOGUE();
  return real<OpenFn>("open")(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  FAKE_OPEN_PROLOGUE();
  return real<OpenFn>("open64")(path, flags, mode);
}

int openat(int dirfd, const char* path, int flags, ...) {
  FAKE_OPEN_PROLOGUE();
  return real<OpenatFn>("openat")(dirfd, path, flags, mode);
}

int openat64(int dirfd, const char* path, int flags, ...) {
  FAKE_OPEN_PROLOGUE();
  return real<OpenatFn>("openat64")(dirfd, path, flags, mode);
}

int close(int fd) {
  {
    std::unique_lock<std::mutex> lock(g_mutex);
    if (Dev* d = find(fd)) {
      d->streaming = false;
      stopProducer(*d, lock);
      freeBuffers(*d);
      g_devs->erase(fd);
    }
  }
  return real<CloseFn>("close")(fd);
}

int ioctl(int fd, unsigned long req, ...) {
  va_list ap;
  va_start(ap, req);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  for (;;) {
    int err;
    bool nonblock = true;
    {
      std::unique_lock<std::mutex> lock(g_mutex);
      Dev* d = find(fd);
      if (!d) break;
      err = fakeIoctl(*d, req, arg, lock);
      d = find(fd);
      nonblock = d ? d->nonblock : true;
    }
    if (err == EAGAIN && req == VIDIOC_DQBUF && !nonblock) {
      ::usleep(1000);  // blocking fd: wait for the next frame
      continue;
    }
    if (err == 0) return 0;
    errno = err;
    return -1;
  }
  return real<IoctlFn>("ioctl")(fd, req, arg);
}

void* mmap(void* addr, size_t len, int prot, int flags, int fd, off_t off) {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (Dev* d = find(fd)) {
      for (Buf& b : d->bufs) {
        const size_t i = static_cast<size_t>(&b - d->bufs.data());
        if (static_cast<size_t>(off) == i * b.len && len <= b.len) {
          b.mapped = true;
          return b.mem;
        }
      }
      errno = EINVAL;
      return MAP_FAILED;
    }
  }
  return real<MmapFn>("mmap")(addr, len, prot, flags, fd, off);
}

void* mmap64(void* addr, size_t len, int prot, int flags, int fd, off_t off) {
  return mmap(addr, len, prot, flags, fd, off);
}

int munmap(void* addr, size_t len) {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_mappings && g_mappings->count(addr)) {
      const size_t real_len = (*g_mappings)[addr];
      for (auto& [fd, d] : *g_devs)
        for (Buf& b : d->bufs)
          if (b.mem == addr) {
            b.mapped = false;  // still owned by the device: freed with its buffers
            return 0;
          }
      g_mappings->erase(addr);  // device already closed: free now
      return real<MunmapFn>("munmap")(addr, real_len);
    }
  }
  return real<MunmapFn>("munmap")(addr, len);
}

int poll(pollfd* fds, nfds_t n, int timeout) {
  bool any = false;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    for (nfds_t i = 0; i < n; ++i) any |= find(fds[i].fd) != nullptr;
  }
  if (!any) return real<PollFn>("poll")(fds, n, timeout);
  const double deadline = timeout < 0 ? 1e300 : now() + timeout * 1e-3;
  for (;;) {
    int ready = 0;
    bool others = false;
    for (nfds_t i = 0; i < n; ++i) {
      std::unique_lock<std::mutex> lock(g_mutex);
      if (Dev* d = find(fds[i].fd)) {
        fds[i].revents = fakeRevents(*d, fds[i].events);
      } else {
        lock.unlock();
        others = true;
        real<PollFn>("poll")(&fds[i], 1, 0);
      }
      if (fds[i].revents) ++ready;
    }
    const double t = now();
    if (ready > 0 || t >= deadline) return ready;
    // Wait for the sensor thread (or a slice, to look at other descriptors).
    const double wait = std::min(deadline - t, others ? 0.002 : 0.05);
    std::unique_lock<std::mutex> lock(g_mutex);
    g_frame_ready.wait_for(lock, std::chrono::microseconds(static_cast<long>(wait * 1e6) + 1));
  }
}

int select(int nfds, fd_set* rd, fd_set* wr, fd_set* ex, timeval* tv) {
  std::vector<int> fake;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_devs)
      for (auto& [fd, dev] : *g_devs)
        if (fd < nfds && rd && FD_ISSET(fd, rd)) fake.push_back(fd);
  }
  if (fake.empty()) return real<SelectFn>("select")(nfds, rd, wr, ex, tv);
  // Only the fake descriptors are watched (enough for capture loops).
  const double deadline = tv ? now() + tv->tv_sec + tv->tv_usec * 1e-6 : 1e300;
  for (;;) {
    int ready = 0;
    fd_set out;
    FD_ZERO(&out);
    for (int fd : fake) {
      std::lock_guard<std::mutex> lock(g_mutex);
      Dev* d = find(fd);
      if (!d || fakeRevents(*d, POLLIN)) {
        FD_SET(fd, &out);
        ++ready;
      }
    }
    if (ready > 0 || now() >= deadline) {
      if (rd) *rd = out;
      if (wr) FD_ZERO(wr);
      if (ex) FD_ZERO(ex);
      return ready;
    }
    ::usleep(1000);
  }
}

}  // extern "C"

