// Internal state of the fake V4L2 camera (libfake_v4l2.so): one emulated UVC
// ZED per open file descriptor. fake_v4l2.cc holds the libc interposers.
#pragma once

#include <dlfcn.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdarg.h>
#include <sys/mman.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <condition_variable>
#include <string>
#include <thread>
#include <vector>

#include "fake_frames.h"


namespace fake_v4l2 {

template <class F>
F real(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}
using OpenFn = int (*)(const char*, int, ...);
using OpenatFn = int (*)(int, const char*, int, ...);
using CloseFn = int (*)(int);
using IoctlFn = int (*)(int, unsigned long, ...);
using MmapFn = void* (*)(void*, size_t, int, int, int, off_t);
using MunmapFn = int (*)(void*, size_t);
using PollFn = int (*)(pollfd*, nfds_t, int);
using SelectFn = int (*)(int, fd_set*, fd_set*, fd_set*, timeval*);

inline double now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

struct Size {
  int w, h;
};

struct Buf {
  void* mem = nullptr;
  size_t len = 0;
  bool queued = false, done = false, mapped = false;
  std::uint32_t sequence = 0, flags = 0, bytesused = 0;
  double ts = 0;
};

struct Dev {
  bool nonblock = false;
  std::vector<Size> sizes;
  Size fmt{1344, 376};
  int fps = 30;
  std::vector<Buf> bufs;
  std::deque<int> queued, done;
  bool streaming = false, gone = false;
  double t_on = 0;
  std::uint64_t next_k = 0, dequeued = 0;
  long unplug_after = -1, eio_every = 0;
  long stall_every = 0, stall_ms = 0;  // FAKE_V4L2_STALL_EVERY / _MS: the sensor pauses
  std::uint64_t limit = UINT64_MAX;
  std::shared_ptr<fake_v4l2::FrameSource> source;
  std::thread producer;  // the "sensor": fills queued buffers in real time while streaming
  std::atomic<bool> run{false};
};

extern std::mutex g_mutex;
extern std::condition_variable g_frame_ready;                  // a buffer became done / state changed
extern std::map<int, std::unique_ptr<Dev>>* g_devs;           // fd -> device (leaked on purpose)
extern std::map<void*, size_t>* g_mappings;                    // fake buffer memory -> length

// All with g_mutex held.
Dev* find(int fd);
void freeBuffers(Dev& d);
// Stops the sensor thread (releases `lock` while joining).
void stopProducer(Dev& d, std::unique_lock<std::mutex>& lock);
// V4L2 ioctl emulation: 0 or an errno value.
int fakeIoctl(Dev& d, unsigned long req, void* arg, std::unique_lock<std::mutex>& lock);
// poll() readiness of a device.
short fakeRevents(Dev& d, short events);

// Opens the emulated device if `path` is FAKE_V4L2_DEVICE: a descriptor, -1
// (errno set) on failure, -2 if `path` is not the fake device. Takes g_mutex.
int openFake(const char* path, int flags);

}  // namespace fake_v4l2
