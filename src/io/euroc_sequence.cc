// EuRoC ASL layout: <root>/cam0|cam1/{data.csv, data/*.png, sensor.yaml}.
#include <cstdlib>

#include "dymslam/core/logging.h"
#include "dymslam/io/euroc.h"
#include "sequence_impl.h"
#include "text_util.h"

namespace dymslam::io_detail {

namespace {
constexpr std::int64_t kMatchToleranceNs = 1000000;  // 1 ms
}

Result<std::unique_ptr<StereoSequence>> openEuroc(const std::string& root, const SequenceOptions& opts) {
  const std::string c0 = joinPath(root, "cam0"), c1 = joinPath(root, "cam1");
  for (const std::string& d : {c0, c1, joinPath(c0, "data"), joinPath(c1, "data")})
    if (!isDirectory(d)) return Error{d + ": EuRoC camera directory missing"};
  auto l = loadEurocCsv(joinPath(c0, "data.csv"));
  if (!l) return l.error();
  auto r = loadEurocCsv(joinPath(c1, "data.csv"));
  if (!r) return r.error();

  StereoCalibration calib;
  const bool from_settings = !opts.settings_path.empty() && settingsHaveCamera(opts.settings_path);
  if (from_settings) {
    auto c = calibrationFromSettings(opts.settings_path, cv::Size());
    if (!c) return c.error();
    calib = std::move(*c);
  } else {
    auto c = loadEurocCalibration(joinPath(c0, "sensor.yaml"), joinPath(c1, "sensor.yaml"));
    if (!c) return c.error();
    calib = std::move(*c);
  }
  auto rect = StereoRectifier::create(calib);
  if (!rect) return Error{(from_settings ? opts.settings_path : joinPath(c0, "sensor.yaml")) + ": " + rect.message()};

  // Both lists increase strictly: merge, pairing entries within the tolerance.
  std::vector<FrameFiles> frames;
  size_t i = 0, j = 0, dropped_l = 0, dropped_r = 0;
  while (i < l->size() && j < r->size()) {
    const auto& a = (*l)[i];
    const auto& b = (*r)[j];
    const std::int64_t d = a.timestamp_ns - b.timestamp_ns;
    if (std::llabs(d) <= kMatchToleranceNs) {
      FrameFiles f;
      f.left = joinPath(joinPath(c0, "data"), a.filename);
      f.right = joinPath(joinPath(c1, "data"), b.filename);
      f.timestamp = static_cast<double>(a.timestamp_ns) * 1e-9;
      f.name = std::to_string(a.timestamp_ns);
      frames.push_back(std::move(f));
      ++i;
      ++j;
    } else if (d < 0) {
      ++i;
      ++dropped_l;
    } else {
      ++j;
      ++dropped_r;
    }
  }
  dropped_l += l->size() - i;
  dropped_r += r->size() - j;
  if (dropped_l || dropped_r) {
    LOG_WARN << root << ": dropped " << dropped_l << " cam0 and " << dropped_r
             << " cam1 images without a partner within 1 ms";
  }
  if (frames.empty()) return Error{root + ": no stereo pairs (zero frames after matching cam0/cam1 timestamps)"};
  return std::unique_ptr<StereoSequence>(
      std::make_unique<FileSequence>("euroc", std::move(*rect), std::move(frames), true));
}

}  // namespace dymslam::io_detail
