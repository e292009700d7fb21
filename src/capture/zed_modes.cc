#include "dymslam/capture/zed_modes.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "dymslam/io/kitti_calib.h"
#include "dymslam/io/orbslam_settings.h"

namespace dymslam {

std::string fourccToString(std::uint32_t code) {
  std::string s(4, '.');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    if (std::isprint(static_cast<unsigned char>(c))) s[i] = c;
  }
  return s;
}

cv::Size zedFrameSize(ZedResolution res) { return cv::Size(2 * zedWidth(res), zedHeight(res)); }

std::vector<int> zedFrameRates(ZedResolution res) {
  switch (res) {
    case ZedResolution::kVGA: return {15, 30, 60, 100};
    case ZedResolution::kHD720: return {15, 30, 60};
    case ZedResolution::kHD1080: return {15, 30};
    case ZedResolution::kHD2K: return {15};
  }
  return {};
}

const char* zedModeName(ZedResolution res) {
  switch (res) {
    case ZedResolution::kVGA: return "vga";
    case ZedResolution::kHD720: return "hd720";
    case ZedResolution::kHD1080: return "hd1080";
    case ZedResolution::kHD2K: return "hd2k";
  }
  return "?";
}

Status checkZedMode(ZedResolution res, int fps) {
  const std::vector<int> rates = zedFrameRates(res);
  if (std::find(rates.begin(), rates.end(), fps) != rates.end()) return Status::Ok();
  std::ostringstream os;
  os << "the ZED does not offer " << fps << " fps at " << zedModeName(res) << " ("
     << zedFrameSize(res).width << "x" << zedFrameSize(res).height << "); valid rates:";
  for (int r : rates) os << " " << r;
  return Error{os.str()};
}

std::optional<ZedResolution> zedResolutionForFrame(int width, int height) {
  for (ZedResolution r :
       {ZedResolution::kVGA, ZedResolution::kHD720, ZedResolution::kHD1080, ZedResolution::kHD2K}) {
    if (zedFrameSize(r) == cv::Size(width, height)) return r;
  }
  return std::nullopt;
}

Status yuyvSideBySideToBgr(const cv::Mat& yuyv, cv::Mat& left_bgr, cv::Mat& right_bgr) {
  if (yuyv.type() != CV_8UC2 || yuyv.empty())
    return Error{"YUYV frame: expected a non-empty 2-channel 8-bit image"};
  if (yuyv.cols % 4 != 0)
    return Error{"YUYV side-by-side frame: width " + std::to_string(yuyv.cols) +
                 " is not a multiple of 4 (each eye needs an even width)"};
  const int eye = yuyv.cols / 2;
  cv::cvtColor(yuyv(cv::Rect(0, 0, eye, yuyv.rows)), left_bgr, cv::COLOR_YUV2BGR_YUYV);
  cv::cvtColor(yuyv(cv::Rect(eye, 0, eye, yuyv.rows)), right_bgr, cv::COLOR_YUV2BGR_YUYV);
  return Status::Ok();
}

namespace {
inline std::uint8_t clamp8(double v) {
  return static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, v + 0.5)));
}
// One eye into columns [x0, x0 + w) of the YUYV image.
void eyeToYuyv(const cv::Mat& bgr, cv::Mat& yuyv, int x0) {
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
    std::uint8_t* out = yuyv.ptr<std::uint8_t>(y) + 2 * x0;
    for (int x = 0; x + 1 < bgr.cols; x += 2) {
      double yy[2], u = 0, v = 0;
      for (int k = 0; k < 2; ++k) {
        const double b = in[x + k][0], g = in[x + k][1], r = in[x + k][2];
        yy[k] = 16.0 + 0.2568 * r + 0.5041 * g + 0.0979 * b;
        u += 128.0 - 0.1482 * r - 0.2910 * g + 0.4392 * b;
        v += 128.0 + 0.4392 * r - 0.3678 * g - 0.0714 * b;
      }
      out[2 * x + 0] = clamp8(yy[0]);
      out[2 * x + 1] = clamp8(u / 2);
      out[2 * x + 2] = clamp8(yy[1]);
      out[2 * x + 3] = clamp8(v / 2);
    }
  }
}
}  // namespace

Status bgrToYuyvSideBySide(const cv::Mat& left_bgr, const cv::Mat& right_bgr, cv::Mat& yuyv) {
  if (left_bgr.type() != CV_8UC3 || right_bgr.type() != CV_8UC3 || left_bgr.size() != right_bgr.size() ||
      left_bgr.empty() || left_bgr.cols % 2 != 0)
    return Error{"bgrToYuyvSideBySide: expected two BGR images of the same size with an even width"};
  yuyv.create(left_bgr.rows, 2 * left_bgr.cols, CV_8UC2);
  eyeToYuyv(left_bgr, yuyv, 0);
  eyeToYuyv(right_bgr, yuyv, left_bgr.cols);
  return Status::Ok();
}

namespace {
std::string lowerExtension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
}  // namespace

Result<StereoRectifier> loadCaptureRectifier(const std::string& calib_path, ZedResolution res) {
  const std::string ext = lowerExtension(calib_path);
  const int w = zedWidth(res), h = zedHeight(res);
  Result<StereoCalibration> calib = Error{""};
  if (ext == "conf") {
    calib = loadZedConf(calib_path, res);
  } else if (ext == "yaml" || ext == "yml") {
    calib = loadOrbSlamSettings(calib_path);
  } else if (ext == "txt") {
    calib = loadKittiCalib(calib_path, /*gray=*/false);
  } else {
    return Error{"calibration '" + calib_path +
                 "': unknown kind (expected a ZED SN<serial>.conf, a settings .yaml or a KITTI calib.txt)"};
  }
  if (!calib) return calib.error();
  StereoCalibration c = std::move(calib.value());
  fillImageSize(c, w, h);
  if (c.left.width != w || c.left.height != h || c.right.width != w || c.right.height != h) {
    return Error{"calibration '" + calib_path + "' is for " + std::to_string(c.left.width) + "x" +
                 std::to_string(c.left.height) + " images but the camera delivers " + std::to_string(w) +
                 "x" + std::to_string(h) + " per eye at " + zedModeName(res) +
                 " (pick the matching --resolution or calibration)"};
  }
  Result<StereoRectifier> rect = StereoRectifier::create(c);
  if (!rect) return Error{"calibration '" + calib_path + "': " + rect.message()};
  return rect;
}

}  // namespace dymslam
