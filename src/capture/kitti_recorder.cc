#include "dymslam/capture/kitti_recorder.h"

#include <cerrno>
#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "dymslam/core/atomic_file.h"

namespace dymslam {

std::string kittiCalibText(const StereoRig& rig) {
  std::string out;
  char line[512];
  for (int cam = 0; cam < 4; ++cam) {
    const double tx = (cam % 2 == 1) ? -rig.fx * rig.baseline : 0.0;
    std::snprintf(line, sizeof(line),
                  "P%d: %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e\n", cam,
                  rig.fx, 0.0, rig.cx, tx, 0.0, rig.fy, rig.cy, 0.0, 0.0, 0.0, 1.0, 0.0);
    out += line;
  }
  return out;
}

Result<std::unique_ptr<KittiRecorder>> KittiRecorder::create(const std::string& dir, const StereoRig& rig,
                                                             const std::string& ext) {
  if (ext != "png" && ext != "jpg") return Error{"recording format '" + ext + "': expected png or jpg"};
  Status st = rig.check();
  if (!st) return Error{"cannot record to '" + dir + "': " + st.message()};
  for (const char* sub : {"/image_2", "/image_3"}) {
    st = makeDirs(dir + sub);
    if (!st) return Error{st.message()};
  }
  st = writeFileAtomic(dir + "/calib.txt", kittiCalibText(rig));
  if (!st) return Error{st.message()};
  std::unique_ptr<KittiRecorder> rec(new KittiRecorder(dir, rig, ext));
  rec->times_ = std::fopen((dir + "/times.txt").c_str(), "w");
  rec->frames_ = std::fopen((dir + "/frames.txt").c_str(), "w");
  if (!rec->times_ || !rec->frames_)
    return Error{"cannot write '" + dir + "/times.txt': " + std::strerror(errno)};
  std::fputs("# n index timestamp_s (n: recorded frame, index: source frame number)\n", rec->frames_);
  return rec;
}

KittiRecorder::~KittiRecorder() {
  if (times_) std::fclose(times_);
  if (frames_) std::fclose(frames_);
}

Status KittiRecorder::write(const StereoFrame& frame) {
  if (frame.left.cols != rig_.width || frame.left.rows != rig_.height || frame.right.size() != frame.left.size())
    return Error{"recording to '" + dir_ + "': frame " + std::to_string(frame.index) + " is " +
                 std::to_string(frame.left.cols) + "x" + std::to_string(frame.left.rows) + ", expected " +
                 std::to_string(rig_.width) + "x" + std::to_string(rig_.height)};
  char name[32];
  std::snprintf(name, sizeof(name), "%06llu.", static_cast<unsigned long long>(count_));
  const std::string l = dir_ + "/image_2/" + name + ext_, r = dir_ + "/image_3/" + name + ext_;
  std::vector<int> params;
  if (ext_ == "jpg") params = {cv::IMWRITE_JPEG_QUALITY, 95};
  if (ext_ == "png") params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  try {
    if (!cv::imwrite(l, frame.left, params)) return Error{"cannot write '" + l + "'"};
    if (!cv::imwrite(r, frame.right, params)) return Error{"cannot write '" + r + "'"};
  } catch (const cv::Exception& e) {
    return Error{"cannot write '" + l + "': " + e.what()};
  }
  if (std::fprintf(times_, "%.9f\n", frame.timestamp) < 0 || std::fflush(times_) != 0 ||
      std::fprintf(frames_, "%llu %llu %.9f\n", static_cast<unsigned long long>(count_),
                   static_cast<unsigned long long>(frame.index), frame.timestamp) < 0 ||
      std::fflush(frames_) != 0)
    return Error{"cannot write '" + dir_ + "/times.txt': " + std::strerror(errno)};
  ++count_;
  return Status::Ok();
}

}  // namespace dymslam
