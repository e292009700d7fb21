#include "fake_frames.h"

#include <dirent.h>

#include <algorithm>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fake_v4l2 {

namespace {

std::vector<std::string> imagesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 4 && (n.compare(n.size() - 4, 4, ".jpg") == 0 || n.compare(n.size() - 4, 4, ".png") == 0))
        names.push_back(n);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

inline std::uint8_t clamp8(double v) { return static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, v + 0.5))); }

// BGR -> YUYV (BT.601 limited range, as COLOR_YUV2BGR_YUYV expects).
void eyeToYuyv(const cv::Mat& bgr, std::uint8_t* out, std::size_t stride, int x0) {
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
    std::uint8_t* o = out + y * stride + 2 * x0;
    for (int x = 0; x + 1 < bgr.cols; x += 2) {
      double yy[2], u = 0, v = 0;
      for (int k = 0; k < 2; ++k) {
        const double b = in[x + k][0], g = in[x + k][1], r = in[x + k][2];
        yy[k] = 16.0 + 0.2568 * r + 0.5041 * g + 0.0979 * b;
        u += 128.0 - 0.1482 * r - 0.2910 * g + 0.4392 * b;
        v += 128.0 + 0.4392 * r - 0.3678 * g - 0.0714 * b;
      }
      o[2 * x] = clamp8(yy[0]);
      o[2 * x + 1] = clamp8(u / 2);
      o[2 * x + 2] = clamp8(yy[1]);
      o[2 * x + 3] = clamp8(v / 2);
    }
  }
}

cv::Mat loadEye(const std::string& path, int w, int h) {
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) return cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 255));  // unreadable: red frame
  if (img.cols != w || img.rows != h) cv::resize(img, img, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  return img;
}

}  // namespace

FrameSource::FrameSource(const std::string& dir) {
  if (dir.empty()) return;
  const std::vector<std::string> l = imagesIn(dir + "/image_2"), r = imagesIn(dir + "/image_3");
  for (const std::string& n : l) {
    if (!std::binary_search(r.begin(), r.end(), n)) continue;
    left_.push_back(dir + "/image_2/" + n);
    right_.push_back(dir + "/image_3/" + n);
  }
  if (left_.empty()) error_ = "no image_2/image_3 pairs in '" + dir + "'";
}

void FrameSource::render(std::uint64_t k, int width, int height, std::size_t stride, std::uint8_t* out) const {
  const int eye = width / 2;
  if (left_.empty()) {
    // Synthetic: a gradient moving by k pixels; the right eye shifted by 8 pixels.
    for (int y = 0; y < height; ++y) {
      std::uint8_t* o = out + y * stride;
      for (int x = 0; x < width; ++x) {
        const int ex = x < eye ? x : x - eye + 8;
        o[2 * x] = static_cast<std::uint8_t>(16 + ((ex + static_cast<int>(k) + y / 4) * 3) % 220);
        o[2 * x + 1] = 128;
      }
    }
    return;
  }
  const std::size_t i = static_cast<std::size_t>(k % left_.size());
  eyeToYuyv(loadEye(left_[i], eye, height), out, stride, 0);
  eyeToYuyv(loadEye(right_[i], eye, height), out, stride, eye);
}

}  // namespace fake_v4l2
