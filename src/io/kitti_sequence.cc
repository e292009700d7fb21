// KITTI odometry layout: image_2/3 (colour) or image_0/1 (gray), calib.txt, times.txt.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/logging.h"
#include "dymslam/io/kitti_calib.h"
#include "sequence_impl.h"
#include "text_util.h"

namespace dymslam::io_detail {

namespace {

Result<std::vector<double>> readTimes(const std::string& path, size_t n) {
  auto text = readFile(path);
  if (!text) return Error{path + ": cannot read timestamps (" + text.message() + ")"};
  std::vector<double> t;
  const auto lines = splitLines(*text);
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    const std::string s = trim(lines[ln]);
    if (s.empty() || s[0] == '#') continue;
    const auto toks = splitWhitespace(s);
    auto v = parseDouble(toks[0]);
    if (!v) return Error{path + ": line " + std::to_string(ln + 1) + ": '" + toks[0] + "' is not a time in seconds"};
    if (!t.empty() && !(*v > t.back()))
      return Error{path + ": line " + std::to_string(ln + 1) + ": timestamp " + toks[0] +
                   " is not greater than the previous one (timestamps must increase)"};
    t.push_back(*v);
  }
  if (t.size() != n)
    return Error{path + ": has " + std::to_string(t.size()) + " timestamps but there are " + std::to_string(n) +
                 " frames"};
  return t;
}

std::string stem(const std::string& file) {
  const size_t dot = file.rfind('.');
  return dot == std::string::npos ? file : file.substr(0, dot);
}

}  // namespace

Result<std::unique_ptr<StereoSequence>> openKitti(const std::string& dir, const SequenceOptions& opts) {
  const bool has_colour = isDirectory(joinPath(dir, "image_2")) && isDirectory(joinPath(dir, "image_3"));
  const bool has_gray = isDirectory(joinPath(dir, "image_0")) && isDirectory(joinPath(dir, "image_1"));
  bool colour_dirs;
  if (has_colour && (!opts.gray || !has_gray)) colour_dirs = true;
  else if (has_gray) colour_dirs = false;
  else
    return Error{dir + ": KITTI layout needs both image_2 and image_3 (colour) or image_0 and image_1 (gray)"};
  const std::string ldir = joinPath(dir, colour_dirs ? "image_2" : "image_0");
  const std::string rdir = joinPath(dir, colour_dirs ? "image_3" : "image_1");
  const bool gray = !colour_dirs || opts.gray;

  const std::vector<std::string> exts = {".png", ".jpg", ".jpeg"};
  const auto lfiles = listFiles(ldir, exts), rfiles = listFiles(rdir, exts);
  if (lfiles.empty()) return Error{ldir + ": no .png/.jpg images (zero frames)"};
  if (lfiles.size() != rfiles.size())
    return Error{dir + ": left/right image counts differ (" + ldir + ": " + std::to_string(lfiles.size()) + ", " +
                 rdir + ": " + std::to_string(rfiles.size()) + ")"};
  for (size_t i = 0; i < lfiles.size(); ++i)
    if (stem(lfiles[i]) != stem(rfiles[i]))
      return Error{dir + ": left/right images do not pair up: " + joinPath(ldir, lfiles[i]) + " vs " +
                   joinPath(rdir, rfiles[i])};

  std::vector<double> times;
  const std::string tpath = joinPath(dir, "times.txt");
  if (!isRegularFile(tpath) && std::filesystem::exists(tpath)) return Error{tpath + " " + notAFileReason(tpath)};
  if (isRegularFile(tpath)) {
    auto t = readTimes(tpath, lfiles.size());
    if (!t) return t.error();
    times = std::move(*t);
  } else {
    LOG_WARN << dir << ": no times.txt; assuming 10 Hz (timestamp = frame / 10)";
    for (size_t i = 0; i < lfiles.size(); ++i) times.push_back(static_cast<double>(i) / 10.0);
  }

  // The image size (calib.txt does not carry one): the one most of a few images have (the
  // first two pairs, the middle and the last left image), so that one odd or unreadable image
  // does not set it for the whole run (every other frame would be skipped as the wrong size).
  cv::Size size;
  {
    std::vector<std::string> probe = {joinPath(ldir, lfiles[0]), joinPath(rdir, rfiles[0])};
    for (std::size_t i : {std::size_t{1}, lfiles.size() / 2, lfiles.size() - 1})
      if (i < lfiles.size() && i > 0) probe.push_back(joinPath(ldir, lfiles[i]));
    if (lfiles.size() > 1) probe.push_back(joinPath(rdir, rfiles[1]));
    std::vector<std::pair<cv::Size, int>> votes;
    std::string first_error;
    for (const std::string& p : probe) {
      auto im = readImage(p, gray);
      if (!im) {
        if (first_error.empty()) first_error = im.message();
        continue;
      }
      auto it = std::find_if(votes.begin(), votes.end(), [&](const auto& v) { return v.first == im->size(); });
      if (it == votes.end()) votes.push_back({im->size(), 1});
      else ++it->second;
    }
    if (votes.empty()) return Error{first_error};
    size = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  }

  StereoCalibration calib;
  // A settings file with only module parameters (no camera) leaves calib.txt in charge.
  const bool from_settings = !opts.settings_path.empty() && settingsHaveCamera(opts.settings_path);
  if (from_settings) {
    auto c = calibrationFromSettings(opts.settings_path, size);
    if (!c) return c.error();
    calib = std::move(*c);
  } else {
    std::string cpath = joinPath(dir, "calib.txt");
    if (!isRegularFile(cpath) && isRegularFile(joinPath(dir, "calib_cam_to_cam.txt")))
      cpath = joinPath(dir, "calib_cam_to_cam.txt");
    if (!isRegularFile(cpath)) return Error{cpath + ": calibration missing (or pass a settings YAML)"};
    auto c = loadKittiCalib(cpath, !colour_dirs);
    if (!c) return c.error();
    calib = std::move(*c);
    fillImageSize(calib, size.width, size.height);
  }
  auto rect = StereoRectifier::create(calib);
  if (!rect) return Error{(from_settings ? opts.settings_path : dir) + ": " + rect.message()};

  std::vector<FrameFiles> frames(lfiles.size());
  for (size_t i = 0; i < lfiles.size(); ++i) {
    frames[i].left = joinPath(ldir, lfiles[i]);
    frames[i].right = joinPath(rdir, rfiles[i]);
    frames[i].timestamp = times[i];
    frames[i].name = stem(lfiles[i]);
  }
  return std::unique_ptr<StereoSequence>(
      std::make_unique<FileSequence>("kitti", std::move(*rect), std::move(frames), gray));
}

}  // namespace dymslam::io_detail
