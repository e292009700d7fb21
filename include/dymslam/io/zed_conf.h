// Stereolabs ZED factory calibration "SN<serial>.conf" (INI format).
//
//   [LEFT_CAM_HD]  fx= fy= cx= cy= k1= k2= p1= p2= k3=   (also RIGHT_CAM_*, *_VGA/FHD/2K)
//   [STEREO]       Baseline= (mm)  TY= TZ= (mm, optionally TY_HD= ...)
//                  CV_HD= RX_HD= RZ_HD= (radians; Rodrigues vector (RX, CV, RZ))
// The right camera's pose in the left camera is T_left_right = [Rodrigues(RX, CV, RZ) |
// (Baseline, TY, TZ) / 1000]. The result is unrectified and distorted; use
// StereoRectifier to get the rig.
#pragma once

#include <string>

#include "dymslam/core/result.h"
#include "dymslam/io/calibration.h"

namespace dymslam {

enum class ZedResolution { kVGA, kHD720, kHD1080, kHD2K };

// "vga" 672x376, "hd720" 1280x720, "hd1080" 1920x1080, "hd2k" 2208x1242
// (also accepts "HD", "FHD", "2K", case-insensitive).
Result<ZedResolution> parseZedResolution(const std::string& name);
const char* zedSectionSuffix(ZedResolution res);  // "VGA", "HD", "FHD", "2K"
int zedWidth(ZedResolution res);
int zedHeight(ZedResolution res);

Result<StereoCalibration> loadZedConf(const std::string& path, ZedResolution res);
// From the file's text; `path` names the source in messages.
Result<StereoCalibration> parseZedConf(const std::string& text, const std::string& path, ZedResolution res);

}  // namespace dymslam
