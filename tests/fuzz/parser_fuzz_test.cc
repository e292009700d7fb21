// Deterministic mutation fuzzing of every reader of a user's file: calib.txt, times.txt, KITTI
// poses, objects.txt, TUM trajectories, the settings YAML (module and ORB-SLAM camera), the ZED
// SN.conf, EuRoC sensor.yaml and data.csv, PLY and mask PNGs. From a valid seed each case
// applies a few mutations (byte flips, truncation, dropped and repeated lines, special numbers,
// binary junk; fixed random seeds) and the reader must return a value or an error with a
// message: no exception may leave it (the programs would abort) and no crash.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/temp_dir.h"
#include "dymslam/core/atomic_file.h"
#include "dymslam/core/ply_io.h"
#include "dymslam/eval/mask_metrics.h"
#include "dymslam/io/euroc.h"
#include "dymslam/io/kitti_calib.h"
#include "dymslam/io/orbslam_settings.h"
#include "dymslam/io/zed_conf.h"
#include "dymslam/system/system.h"
#include "dymslam/trajectory/ground_truth.h"
#include "dymslam/trajectory/kitti.h"
#include "dymslam/trajectory/trajectory.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

const std::string kSrc = DYMSLAM_SOURCE_DIR;
constexpr int kCases = 1000;  // per reader

std::string fileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= s.size()) {
    const std::size_t b = s.find('\n', a);
    out.push_back(s.substr(a, (b == std::string::npos ? s.size() : b) - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

std::string join(const std::vector<std::string>& ls) {
  std::string out;
  for (std::size_t i = 0; i < ls.size(); ++i) out += ls[i] + (i + 1 < ls.size() ? "\n" : "");
  return out;
}

// One to three mutations of `s`.
std::string mutate(const std::string& seed, std::mt19937* rng) {
  static const char* kSpecial[] = {"nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0",
                                   "99999999999999999999", "4294967296", "-2147483649", "", "0x1F", "1,5",
                                   "--1", "1e", ".", "+", "\xff\xfe"};
  std::string s = seed;
  const int n = 1 + static_cast<int>((*rng)() % 3);
  for (int k = 0; k < n; ++k) {
    switch ((*rng)() % 6) {
      case 0:  // flip bytes
        for (int j = 0, m = 1 + static_cast<int>((*rng)() % 4); j < m && !s.empty(); ++j)
          s[(*rng)() % s.size()] = static_cast<char>((*rng)() % 256);
        break;
      case 1:  // truncate
        s.resize(s.empty() ? 0 : (*rng)() % s.size());
        break;
      case 2: {  // drop a line
        auto ls = lines(s);
        if (!ls.empty()) ls.erase(ls.begin() + static_cast<long>((*rng)() % ls.size()));
        s = join(ls);
        break;
      }
      case 3: {  // repeat a line
        auto ls = lines(s);
        if (!ls.empty()) {
          const std::size_t i = (*rng)() % ls.size();
          ls.insert(ls.begin() + static_cast<long>(i), ls[i]);
        }
        s = join(ls);
        break;
      }
      case 4: {  // a number becomes a special one
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i < s.size(); ++i)
          if ((s[i] >= '0' && s[i] <= '9') && (i == 0 || !(s[i - 1] >= '0' && s[i - 1] <= '9') )) starts.push_back(i);
        if (starts.empty()) break;
        const std::size_t a = starts[(*rng)() % starts.size()];
        std::size_t b = a;
        while (b < s.size() && (std::isdigit(static_cast<unsigned char>(s[b])) || s[b] == '.' || s[b] == 'e' || s[b] == '-' || s[b] == '+')) ++b;
        s.replace(a, b - a, kSpecial[(*rng)() % (sizeof(kSpecial) / sizeof(kSpecial[0]))]);
        break;
      }
      default: {  // binary junk
        std::string junk;
        for (int j = 0, m = 1 + static_cast<int>((*rng)() % 16); j < m; ++j) junk += static_cast<char>((*rng)() % 256);
        s.insert(s.empty() ? 0 : (*rng)() % s.size(), junk);
        break;
      }
    }
  }
  return s;
}

struct Target {
  const char* name;
  std::string seed;
  // Reads one mutated input; returns the error message, or "" when it was accepted.
  std::function<std::string(const std::string& text, const std::string& path)> read;
};

template <typename T>
std::string messageOf(const Result<T>& r) {
  return r.ok() ? std::string() : (r.message().empty() ? std::string("(empty message)") : r.message());
}

TEST(ParserFuzz, NoReaderThrowsOrCrashesOnMutatedInput) {
  const std::string tmp = test::uniqueTempDir("dymslam_fuzz");
  struct Cleanup {
    std::string d;
    ~Cleanup() { std::filesystem::remove_all(d); }
  } cleanup{tmp};
  const std::string corridor = kSrc + "/Examples/data/corridor_short";
  const std::vector<double> times = [&] {
    auto t = readTimes(corridor + "/times.txt");
    return t.ok() ? *t : std::vector<double>{};
  }();
  // seeds that are not files of the repository
  const std::string tum = "0.0 0 0 0 0 0 0 1\n0.1 0.01 0 0.5 0 0 0.0998 0.995\n0.2 0.02 0.01 1.0 0 0 0.199 0.98\n";
  const std::string zed =
      "[LEFT_CAM_VGA]\nfx=350.5\nfy=350.25\ncx=336.75\ncy=188.5\nk1=-0.171\nk2=0.0254\np1=0.0003\np2=-0.0001\nk3=0.0011\n\n"
      "[RIGHT_CAM_VGA]\nfx=349.5\nfy=349.75\ncx=334.25\ncy=190.5\nk1=-0.169\nk2=0.0249\np1=0.0002\np2=0.0001\nk3=0.0009\n\n"
      "[STEREO]\nBaseline=119.87\nTY=0.215\nTZ=-0.412\nCV_VGA=0.0063\nRX_VGA=0.0023\nRZ_VGA=-0.0013\n";
  const std::string sensor =
      "%YAML:1.0\nsensor_type: camera\nrate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\n"
      "intrinsics: [458.654, 457.296, 367.215, 248.375]\ndistortion_model: radial-tangential\n"
      "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"
      "T_BS:\n  cols: 4\n  rows: 4\n  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
      "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
      "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
      "         0.0, 0.0, 0.0, 1.0]\n";
  const std::string csv = "#timestamp [ns],filename\n1403636579763555584,1403636579763555584.png\n"
                          "1403636579813555456,1403636579813555456.png\n";
  std::string ply;
  {
    ColoredCloud c;
    c.xyz = {{1.5f, -2.f, 3.25f}, {0.f, 0.f, 0.f}, {-1e3f, 7.f, 0.125f}};
    c.rgb = {{{255, 0, 10}}, {{1, 2, 3}}, {{9, 8, 7}}};
    const std::string p = tmp + "/seed.ply";
    ASSERT_TRUE(writePly(p, c).ok());
    ply = fileText(p);
  }
  std::string png;
  {
    cv::Mat m(24, 32, CV_8UC1, cv::Scalar(0));
    m(cv::Rect(4, 4, 10, 8)).setTo(1);
    m(cv::Rect(18, 10, 8, 8)).setTo(255);
    std::vector<uchar> buf;
    ASSERT_TRUE(cv::imencode(".png", m, buf));
    png.assign(buf.begin(), buf.end());
  }
  const std::vector<Target> targets = {
      {"calib.txt", fileText(corridor + "/calib.txt"),
       [](const std::string& t, const std::string& p) { return messageOf(parseKittiCalib(t, p, false)); }},
      {"times.txt", fileText(corridor + "/times.txt"),
       [](const std::string&, const std::string& p) { return messageOf(readTimes(p)); }},
      {"poses.txt", fileText(corridor + "/poses.txt"),
       [](const std::string& t, const std::string& p) { return messageOf(parseKittiPoses(t, p)); }},
      {"objects.txt", fileText(corridor + "/objects.txt"),
       [&](const std::string& t, const std::string& p) { return messageOf(parseObjects(t, times, p)); }},
      {"trajectory_tum.txt", tum, [](const std::string& t, const std::string& p) { return messageOf(parseTum(t, p)); }},
      {"dev_sequences.yaml", fileText(kSrc + "/third_party_configs/dev_sequences.yaml"),
       [](const std::string&, const std::string& p) {
         const std::string a = messageOf(loadOrbSlamSettings(p)), b = messageOf(loadSystemParams(p));
         return a + b;
       }},
      {"EuRoC.yaml", fileText(kSrc + "/third_party_configs/EuRoC.yaml"),
       [](const std::string&, const std::string& p) { return messageOf(loadOrbSlamSettings(p)); }},
      {"SN.conf", zed,
       [](const std::string& t, const std::string& p) { return messageOf(parseZedConf(t, p, ZedResolution::kVGA)); }},
      {"sensor.yaml", sensor, [](const std::string& t, const std::string& p) { return messageOf(parseEurocSensor(t, p)); }},
      {"data.csv", csv, [](const std::string& t, const std::string& p) { return messageOf(parseEurocCsv(t, p)); }},
      {"map.ply", ply, [](const std::string&, const std::string& p) { return messageOf(readPly(p)); }},
      {"mask.png", png, [](const std::string&, const std::string& p) { return messageOf(readLabelImage(p)); }},
  };
  int cases = 0, rejected = 0;
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    const Target& tg = targets[ti];
    ASSERT_FALSE(tg.seed.empty()) << tg.name;
    const std::string path = tmp + "/" + tg.name;
    {  // the seed itself is accepted
      std::ofstream(path, std::ios::binary) << tg.seed;
      EXPECT_EQ(tg.read(tg.seed, path), "") << tg.name << " seed";
    }
    std::mt19937 rng(1000 + static_cast<unsigned>(ti));
    for (int k = 0; k < kCases; ++k) {
      const std::string text = mutate(tg.seed, &rng);
      std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
      std::string msg;
      try {
        msg = tg.read(text, path);
      } catch (const std::exception& e) {
        ADD_FAILURE() << tg.name << " case " << k << ": exception " << e.what();
        continue;
      } catch (...) {
        ADD_FAILURE() << tg.name << " case " << k << ": unknown exception";
        continue;
      }
      ++cases;
      if (!msg.empty()) ++rejected;
    }
  }
  std::printf("[ fuzz ] %d cases over %zu readers, %d rejected with a message\n", cases, targets.size(), rejected);
  EXPECT_EQ(cases, static_cast<int>(targets.size()) * kCases);
}

}  // namespace
}  // namespace dymslam
