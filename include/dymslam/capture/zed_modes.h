// The ZED's UVC modes (one YUYV frame, left and right side by side), the
// YUYV <-> BGR conversions of such frames and the rectifier for a mode.
//
//   mode            frame (side by side)   fps
//   vga             1344 x 376             15 30 60 100
//   hd720           2560 x 720             15 30 60
//   hd1080          3840 x 1080            15 30
//   hd2k            4416 x 1242            15
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "dymslam/core/result.h"
#include "dymslam/io/stereo_rectifier.h"
#include "dymslam/io/zed_conf.h"

namespace dymslam {

// FourCC code as V4L2 builds it (v4l2_fourcc).
constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24);
}
constexpr std::uint32_t kFourccYUYV = fourcc('Y', 'U', 'Y', 'V');
std::string fourccToString(std::uint32_t code);  // "YUYV"; unprintable bytes as '.'

// Side-by-side frame size of a ZED mode (2 * eye width x eye height).
cv::Size zedFrameSize(ZedResolution res);
// Frame rates the ZED offers in that mode.
std::vector<int> zedFrameRates(ZedResolution res);
// Ok if the ZED offers `fps` in `res`; else an error naming the valid rates.
Status checkZedMode(ZedResolution res, int fps);
// The mode whose side-by-side frame is width x height, if any.
std::optional<ZedResolution> zedResolutionForFrame(int width, int height);
// "vga" | "hd720" | "hd1080" | "hd2k".
const char* zedModeName(ZedResolution res);

// Splits a side-by-side YUYV image (CV_8UC2, width = 2 * eye width, eye width
// even; may be a view with a row stride) into BGR left and right images
// (newly allocated; the source may be released afterwards).
Status yuyvSideBySideToBgr(const cv::Mat& yuyv, cv::Mat& left_bgr, cv::Mat& right_bgr);
// The inverse (BT.601 limited range, the matrix OpenCV's COLOR_YUV2BGR_YUYV
// inverts; chroma averaged over pixel pairs): for tests and fake cameras.
// left/right: CV_8UC3, same size, even width. Output CV_8UC2 (h x 2w).
Status bgrToYuyvSideBySide(const cv::Mat& left_bgr, const cv::Mat& right_bgr, cv::Mat& yuyv);

// The rectifier for frames of mode `res` from a calibration file, chosen by
// extension: ".conf" a ZED factory SN<serial>.conf (the section of `res`),
// ".yaml"/".yml" an ORB-SLAM-style settings YAML, ".txt" a KITTI calib.txt
// (rectified). The calibration's image size must be the mode's eye size.
Result<StereoRectifier> loadCaptureRectifier(const std::string& calib_path, ZedResolution res);

}  // namespace dymslam
