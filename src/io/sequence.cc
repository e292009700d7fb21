#include "dymslam/io/sequence.h"

#include <fstream>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dymslam/io/orbslam_settings.h"
#include "sequence_impl.h"
#include "text_util.h"

namespace dymslam {

namespace io_detail {

namespace {
bool jpegComplete(const std::vector<uchar>& buf) {
  // A complete JPEG ends with the EOI marker FF D9 (possibly followed by padding).
  size_t n = buf.size();
  while (n > 2 && (buf[n - 1] == 0x00 || buf[n - 1] == 0x0A || buf[n - 1] == 0x0D || buf[n - 1] == 0x20)) --n;
  return n >= 4 && buf[n - 2] == 0xFF && buf[n - 1] == 0xD9;
}
}  // namespace

Result<cv::Mat> readImage(const std::string& path, bool gray) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open image (missing or unreadable)"};
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  in.seekg(0, std::ios::beg);
  std::vector<uchar> buf(n > 0 ? static_cast<size_t>(n) : 0);
  if (n > 0 && !in.read(reinterpret_cast<char*>(buf.data()), n)) return Error{path + ": cannot read image file"};
  if (buf.empty()) return Error{path + ": image file is empty"};
  const bool is_jpeg = buf.size() >= 3 && buf[0] == 0xFF && buf[1] == 0xD8 && buf[2] == 0xFF;
  if (is_jpeg && !jpegComplete(buf)) return Error{path + ": corrupt image (truncated JPEG, no end marker)"};
  cv::Mat img;
  try {
    img = cv::imdecode(buf, gray ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return Error{path + ": corrupt image (" + e.err + ")"};
  }
  if (img.empty()) return Error{path + ": corrupt or unsupported image (decoding failed)"};
  if (img.depth() != CV_8U) return Error{path + ": image is not 8-bit"};
  return img;
}

Result<StereoFrame> FileSequence::load(size_t i) const {
  if (i >= frames_.size())
    return Error{"frame " + std::to_string(i) + " out of range (sequence has " + std::to_string(frames_.size()) + ")"};
  const FrameFiles& f = frames_[i];
  auto l = readImage(f.left, gray_);
  if (!l) return l.error();
  auto r = readImage(f.right, gray_);
  if (!r) return r.error();
  const cv::Size want = rect_.inputSize();
  auto sz = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
  if (l->size() != r->size())
    return Error{f.left + " (" + sz(l->size()) + ") and " + f.right + " (" + sz(r->size()) + "): left/right sizes differ"};
  if (l->size() != want)
    return Error{f.left + ": image size " + sz(l->size()) + " differs from the calibration's " + sz(want)};
  StereoFrame frame;
  frame.index = i;
  frame.timestamp = f.timestamp;
  rect_.rectify(*l, *r, frame.left, frame.right);
  return frame;
}

bool settingsHaveCamera(const std::string& path) {
  if (!isRegularFile(path)) return true;  // reported by the settings loader
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return true;
    return !fs["Camera.fx"].empty() || !fs["Camera1.fx"].empty() || !fs["LEFT.K"].empty();
  } catch (const cv::Exception&) {
    return true;
  }
}

Result<StereoCalibration> calibrationFromSettings(const std::string& path, cv::Size image_size) {
  auto calib = loadOrbSlamSettings(path);
  if (!calib) return calib.error();
  const int w = calib->left.width, h = calib->left.height;
  if (w > 0 && !image_size.empty() && (w != image_size.width || h != image_size.height))
    return Error{path + ": Camera.width/height " + std::to_string(w) + "x" + std::to_string(h) +
                 " differ from the images' " + std::to_string(image_size.width) + "x" + std::to_string(image_size.height)};
  if (w <= 0) {
    if (image_size.empty()) return Error{path + ": no image size (Camera.width/Camera.height) given"};
    fillImageSize(*calib, image_size.width, image_size.height);
  }
  return calib;
}

}  // namespace io_detail

Result<std::unique_ptr<StereoSequence>> openSequence(const std::string& dir, const SequenceOptions& opts) {
  using namespace io_detail;
  if (!isDirectory(dir)) return Error{dir + ": sequence directory does not exist"};
  if (isDirectory(joinPath(dir, "mav0/cam0"))) return openEuroc(joinPath(dir, "mav0"), opts);
  if (isDirectory(joinPath(dir, "cam0"))) return openEuroc(dir, opts);
  const bool kitti = (isDirectory(joinPath(dir, "image_2")) || isDirectory(joinPath(dir, "image_3")) ||
                      isDirectory(joinPath(dir, "image_0")) || isDirectory(joinPath(dir, "image_1")));
  if (kitti) return openKitti(dir, opts);
  return Error{dir + ": unknown sequence layout (expected KITTI image_2/image_3 or image_0/image_1, "
                     "or EuRoC mav0/cam0 + cam1)"};
}

Result<StereoRig> rigFromSettings(const std::string& settings_path, cv::Size image_size) {
  auto calib = io_detail::calibrationFromSettings(settings_path, image_size);
  if (!calib) return calib.error();
  auto rect = StereoRectifier::create(*calib);
  if (!rect) return Error{settings_path + ": " + rect.message()};
  return rect->rig();
}

}  // namespace dymslam
