// listDevices(): enumerates V4L2 nodes and what they offer.
#include <dirent.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "dymslam/capture/v4l2_camera.h"
#include "dymslam/capture/zed_modes.h"

namespace dymslam {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::vector<double> frameRates(int fd, std::uint32_t pixfmt, int w, int h) {
  std::vector<double> fps;
  v4l2_frmivalenum iv{};
  iv.pixel_format = pixfmt;
  iv.width = static_cast<std::uint32_t>(w);
  iv.height = static_cast<std::uint32_t>(h);
  for (iv.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &iv) == 0 && iv.index < 64; ++iv.index) {
    if (iv.type != V4L2_FRMIVAL_TYPE_DISCRETE) {
      // Stepwise: report the fastest and slowest rate.
      if (iv.stepwise.min.numerator > 0) fps.push_back(double(iv.stepwise.min.denominator) / iv.stepwise.min.numerator);
      if (iv.stepwise.max.numerator > 0) fps.push_back(double(iv.stepwise.max.denominator) / iv.stepwise.max.numerator);
      break;
    }
    if (iv.discrete.numerator > 0) fps.push_back(double(iv.discrete.denominator) / iv.discrete.numerator);
  }
  std::sort(fps.begin(), fps.end());
  return fps;
}

}  // namespace

DeviceInfo probeDevice(const std::string& path) {
  DeviceInfo info;
  info.path = path;
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    info.error = std::string("cannot open: ") + std::strerror(errno);
    return info;
  }
  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    info.error = std::string("not a V4L2 device: ") + std::strerror(errno);
    ::close(fd);
    return info;
  }
  info.card = reinterpret_cast<const char*>(cap.card);
  info.driver = reinterpret_cast<const char*>(cap.driver);
  info.bus = reinterpret_cast<const char*>(cap.bus_info);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  info.capture = (caps & V4L2_CAP_VIDEO_CAPTURE) != 0;
  info.streaming = (caps & V4L2_CAP_STREAMING) != 0;
  if (info.capture) {
    v4l2_fmtdesc fd_desc{};
    fd_desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    for (fd_desc.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &fd_desc) == 0 && fd_desc.index < 64; ++fd_desc.index) {
      PixelFormatInfo pf;
      pf.fourcc = fd_desc.pixelformat;
      pf.description = reinterpret_cast<const char*>(fd_desc.description);
      v4l2_frmsizeenum fs{};
      fs.pixel_format = pf.fourcc;
      for (fs.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) == 0 && fs.index < 256; ++fs.index) {
        FrameSizeInfo size;
        if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
          size.width = static_cast<int>(fs.discrete.width);
          size.height = static_cast<int>(fs.discrete.height);
          size.min_width = size.width;
          size.min_height = size.height;
        } else {
          size.stepwise = true;
          size.width = static_cast<int>(fs.stepwise.max_width);
          size.height = static_cast<int>(fs.stepwise.max_height);
          size.min_width = static_cast<int>(fs.stepwise.min_width);
          size.min_height = static_cast<int>(fs.stepwise.min_height);
        }
        size.fps = frameRates(fd, pf.fourcc, size.width, size.height);
        pf.sizes.push_back(std::move(size));
        if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
      }
      info.formats.push_back(std::move(pf));
    }
  }
  ::close(fd);
  return info;
}

std::vector<DeviceInfo> listDevices(const std::string& dir) {
  std::vector<std::pair<long, std::string>> nodes;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("video", 0) != 0 || name.size() == 5) continue;
      const std::string num = name.substr(5);
      if (num.find_first_not_of("0123456789") != std::string::npos) continue;
      nodes.emplace_back(std::strtol(num.c_str(), nullptr, 10), dir + "/" + name);
    }
    ::closedir(d);
  }
  std::sort(nodes.begin(), nodes.end());
  std::vector<DeviceInfo> out;
  for (const auto& n : nodes) out.push_back(probeDevice(n.second));
  return out;
}

std::string formatDeviceInfo(const DeviceInfo& info) {
  std::ostringstream os;
  os << info.path;
  if (!info.error.empty()) {
    os << ": " << info.error << "\n";
    return os.str();
  }
  os << ": '" << info.card << "' (driver " << info.driver << ", " << info.bus << ")";
  if (!info.capture) {
    os << ": not a capture device\n";
    return os.str();
  }
  if (!info.streaming) os << " [no streaming I/O]";
  os << "\n";
  if (info.formats.empty()) os << "  (no formats listed)\n";
  for (const PixelFormatInfo& pf : info.formats) {
    os << "  " << fourccToString(pf.fourcc) << " (" << pf.description << ")\n";
    for (const FrameSizeInfo& s : pf.sizes) {
      os << "    ";
      if (s.stepwise)
        os << s.min_width << "x" << s.min_height << " .. " << s.width << "x" << s.height;
      else
        os << s.width << "x" << s.height;
      if (!s.fps.empty()) {
        os << " @";
        for (double f : s.fps) os << " " << f;
        os << " fps";
      }
      if (pf.fourcc == kFourccYUYV && !s.stepwise)
        if (auto r = zedResolutionForFrame(s.width, s.height)) os << "   [ZED " << zedModeName(*r) << "]";
      os << "\n";
    }
  }
  return os.str();
}

}  // namespace dymslam
