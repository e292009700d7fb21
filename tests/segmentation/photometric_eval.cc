// Real-data measurement (not a test): how far direct alignment of one object's pixels
// (object_photometric.h) lands from the true frame-to-frame motion on a dev_* sequence, and
// which of its inputs puts it there. Per frame, with the ground truth's camera and object
// poses, masks and depth, the motion is refined from the true motion and from the static
// world's motion with:
//   pipeline  alignObjectPhotometric as the tracker calls it (region: the box of the object's
//             pixels, local disparity smoothed, pixels the static world explains dropped), fed
//             the true mask's pixels on an 8 px grid with their true disparity as "features";
//   gt        the true depth on the true mask (the best the photometric term can do);
//   disp+mask local disparity (smoothed as the tracker does) on the true mask (depth noise
//             alone), and its disparity error against the truth on the object (RMS, px);
//   gt+box    true depth on every pixel of the region with local disparity (background
//             pixels alone; share of them).
// Errors are rotation angles (deg) of estimate * truth^-1.
// Usage: photometric_eval <sequence_dir> <gt_object_id> [first_frame last_frame] [--gap N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../tracking/sequence_util.h"
#include "dymslam/segmentation/object_photometric.h"
#include "dymslam/tracking/direct_alignment.h"

using namespace dymslam;

namespace {

double angleDeg(const SE3& T) { return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI; }

// The error's turn about the true motion's axis (deg; < 0: the estimate turns less than the
// truth), 0 where the truth hardly turns.
double signedTurnDeg(const SE3& est, const SE3& truth) {
  const Eigen::AngleAxisd t(truth.linear());
  if (t.angle() < 1e-3) return 0;
  const Eigen::AngleAxisd e(est.linear() * truth.linear().transpose());
  return e.angle() * e.axis().dot(t.axis()) * 180.0 / M_PI;
}

cv::Mat grey(const std::string& dir, const char* cam, int i) {
  return cv::imread(test::framePath(dir, cam, i), cv::IMREAD_GRAYSCALE);
}

cv::Mat readPng(const std::string& dir, const char* what, int i) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "/%s/%06d.png", what, i);
  return cv::imread(dir + buf, cv::IMREAD_UNCHANGED);
}

// The normalised box filter of the valid disparities the tracker applies (7 x 7, at least half
// of the window valid).
cv::Mat smooth(const cv::Mat& disp) {
  cv::Mat w = disp > 0, wf, sum, ws;
  w.convertTo(wf, CV_32F, 1.0 / 255);
  cv::boxFilter(disp, sum, CV_32F, cv::Size(7, 7), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(wf, ws, CV_32F, cv::Size(7, 7), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::Mat out(disp.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x)
      if (disp.at<float>(y, x) > 0 && ws.at<float>(y, x) >= 24.5f) out.at<float>(y, x) = sum.at<float>(y, x) / ws.at<float>(y, x);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <sequence_dir> <gt_object_id> [first_frame last_frame] [--gap N]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const int oid = std::atoi(argv[2]);
  int first = 1, last = 1 << 30, gap = 1;
  std::vector<std::string> pos;
  for (int a = 3; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--gap" && a + 1 < argc) gap = std::max(1, std::atoi(argv[++a]));
    else pos.push_back(s);
  }
  if (pos.size() >= 2) first = std::atoi(pos[0].c_str()), last = std::atoi(pos[1].c_str());
  std::vector<SE3> cams;
  if (!test::loadPoses(dir + "/poses.txt", &cams)) {
    std::fprintf(stderr, "cannot read %s/poses.txt\n", dir.c_str());
    return 1;
  }
  const auto objs = test::loadObjectPoses(dir + "/objects.txt");
  const StereoRig rig = test::devRig();
  std::printf("frame turn_deg | pipeline: from_truth from_static | gt | disp+mask (disp_rms_px) | gt+box (bg_share)\n");
  std::vector<double> e_pipe, e_gt, e_disp, e_box;
  std::vector<double> s_pipe, s_gt, s_disp, s_box, s_er, turn;  // signed turn errors, true turns (frames that turn)
  for (int f = std::max(first, gap); f <= last && f < static_cast<int>(cams.size()); ++f) {
    const int p = f - gap;
    const auto of = objs.find(f), op = objs.find(p);
    if (of == objs.end() || op == objs.end() || !of->second.count(oid) || !op->second.count(oid)) continue;
    const cv::Mat Lp = grey(dir, "image_2", p), Lc = grey(dir, "image_2", f), Rc = grey(dir, "image_3", f);
    const cv::Mat M = readPng(dir, "masks", f), D = readPng(dir, "depth", f);
    if (Lp.empty() || Lc.empty() || Rc.empty() || M.empty() || D.empty()) {
      std::fprintf(stderr, "frame %d: missing images, mask or depth\n", f);
      return 1;
    }
    const double bf = rig.bf();
    std::vector<cv::Point2f> pts;
    std::vector<float> disp;
    cv::Mat gt_depth(M.size(), CV_32F, cv::Scalar(0)), gt_mask(M.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < M.rows; ++y)
      for (int x = 0; x < M.cols; ++x) {
        if (M.at<std::uint8_t>(y, x) != oid || D.at<std::uint16_t>(y, x) == 0) continue;
        const float z = D.at<std::uint16_t>(y, x) / 1000.0f;
        gt_depth.at<float>(y, x) = z;
        gt_mask.at<std::uint8_t>(y, x) = 255;
        if (x % 8 == 0 && y % 8 == 0) {
          pts.emplace_back(static_cast<float>(x), static_cast<float>(y));
          disp.push_back(static_cast<float>(bf / z));
        }
      }
    if (pts.size() < 5) continue;
    const SE3 T_static = cams[p].inverse() * cams[f];
    const SE3 truth = (cams[p].inverse() * op->second.at(oid)) * (of->second.at(oid).inverse() * cams[f]);
    const SE3 world_motion = of->second.at(oid) * op->second.at(oid).inverse();
    const ObjectAlignResult r_truth = alignObjectPhotometric(Lp, Lc, Rc, rig, pts, disp, T_static, truth);
    const ObjectAlignResult r_static = alignObjectPhotometric(Lp, Lc, Rc, rig, pts, disp, T_static, T_static);
    const cv::Mat cur = motionCheckImage(Lc), prev = motionCheckImage(Lp);
    PhotometricRefineOptions ro;
    ro.max_shift_px = 20;
    cv::Mat gt_used = gt_depth.clone();
    if (const char* e = std::getenv("EVAL_GTNOISE")) {  // disparity noise (px, iid per pixel)
      cv::RNG rng(static_cast<std::uint64_t>(f));
      for (int y = 0; y < M.rows; ++y)
        for (int x = 0; x < M.cols; ++x) {
          float& z = gt_used.at<float>(y, x);
          if (z > 0) z = static_cast<float>(bf / (bf / z + rng.gaussian(std::atof(e))));
        }
    }
    if (std::getenv("EVAL_GTSMOOTH")) {  // the tracker's 7 x 7 smoothing, in disparity
      cv::Mat dd(M.size(), CV_32F, cv::Scalar(0));
      for (int y = 0; y < M.rows; ++y)
        for (int x = 0; x < M.cols; ++x)
          if (gt_used.at<float>(y, x) > 0) dd.at<float>(y, x) = static_cast<float>(bf / gt_used.at<float>(y, x));
      const cv::Mat sm = smooth(dd);
      for (int y = 0; y < M.rows; ++y)
        for (int x = 0; x < M.cols; ++x) gt_used.at<float>(y, x) = sm.at<float>(y, x) > 0 ? static_cast<float>(bf / sm.at<float>(y, x)) : 0.f;
    }
    const SE3 r_gt = refineMotionPhotometric(cur, gt_used, prev, rig, gt_mask, truth, ro);
    // local disparity in the mask's box (8 px margin), over the true disparities' 10-90 % range +- 1 px
    cv::Rect box = cv::boundingRect(gt_mask);
    box = cv::Rect(box.x - 8, box.y - 8, box.width + 16, box.height + 16) & cv::Rect(0, 0, M.cols, M.rows);
    if (box.width < 16 || box.height < 16) continue;
    std::vector<float> sorted = disp;
    std::sort(sorted.begin(), sorted.end());
    const double lo = std::max(0.5, sorted[sorted.size() / 10] - 1.0), hi = sorted[sorted.size() * 9 / 10] + 1.0;
    const cv::Mat rd = smooth(regionDisparity(Lc, Rc, box, lo, hi, 5));
    cv::Mat d_mask(M.size(), CV_32F, cv::Scalar(0)), box_depth(M.size(), CV_32F, cv::Scalar(0));
    cv::Mat m_mask(M.size(), CV_8U, cv::Scalar(0)), m_box(M.size(), CV_8U, cv::Scalar(0));
    double se = 0;
    int ne = 0, n_bg = 0, n_box = 0;
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x) {
        const float v = rd.at<float>(y, x);
        if (!(v > 0)) continue;
        const int X = x + box.x, Y = y + box.y;
        const bool on = gt_mask.at<std::uint8_t>(Y, X) != 0;
        ++n_box;
        if (!on) ++n_bg;
        if (D.at<std::uint16_t>(Y, X) > 0) {
          box_depth.at<float>(Y, X) = D.at<std::uint16_t>(Y, X) / 1000.0f;
          m_box.at<std::uint8_t>(Y, X) = 255;
        }
        if (on) {
          d_mask.at<float>(Y, X) = static_cast<float>(bf / v);
          m_mask.at<std::uint8_t>(Y, X) = 255;
          const double g = bf / gt_depth.at<float>(Y, X);
          se += (v - g) * (v - g);
          ++ne;
        }
      }
    const SE3 r_disp = refineMotionPhotometric(cur, d_mask, prev, rig, m_mask, truth, ro);
    // the same, the mask eroded (EVAL_ERODE px) and pixels at disparity steps (EVAL_STEP px between neighbours) dropped
    cv::Mat m_er = m_mask.clone();
    if (const char* e = std::getenv("EVAL_ERODE")) {
      const int k = std::atoi(e);
      if (k > 0) cv::erode(m_mask, m_er, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * k + 1, 2 * k + 1)));
    }
    if (const char* e = std::getenv("EVAL_STEP")) {
      const double stp = std::atof(e);
      for (int y = 1; y + 1 < M.rows; ++y)
        for (int x = 1; x + 1 < M.cols; ++x) {
          if (!m_er.at<std::uint8_t>(y, x)) continue;
          const float z = d_mask.at<float>(y, x);
          const double dv = bf / z;
          for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            const float zn = d_mask.at<float>(y + dy, x + dx);
            if (zn > 0 && std::abs(bf / zn - dv) > stp) m_er.at<std::uint8_t>(y, x) = 0;
          }
        }
    }
    const SE3 r_er = refineMotionPhotometric(cur, d_mask, prev, rig, m_er, truth, ro);
    const SE3 r_box = refineMotionPhotometric(cur, box_depth, prev, rig, m_box, truth, ro);
    const double a_pipe = angleDeg(r_truth.T_prev_cur * truth.inverse());
    if (angleDeg(truth) > 0.5) {
      turn.push_back(angleDeg(truth));
      s_pipe.push_back(signedTurnDeg(r_truth.T_prev_cur, truth));
      s_gt.push_back(signedTurnDeg(r_gt, truth));
      s_disp.push_back(signedTurnDeg(r_disp, truth));
      s_box.push_back(signedTurnDeg(r_box, truth));
      s_er.push_back(signedTurnDeg(r_er, truth));
    }
    e_pipe.push_back(a_pipe);
    e_gt.push_back(angleDeg(r_gt * truth.inverse()));
    e_disp.push_back(angleDeg(r_disp * truth.inverse()));
    e_box.push_back(angleDeg(r_box * truth.inverse()));
    std::printf("%5d %6.2f | %6.2f %6.2f | %5.2f | %5.2f (%.3f) | %5.2f (%.2f)\n", f, angleDeg(world_motion), a_pipe,
                angleDeg(r_static.T_prev_cur * truth.inverse()), e_gt.back(), e_disp.back(), std::sqrt(se / std::max(1, ne)),
                e_box.back(), n_box ? static_cast<double>(n_bg) / n_box : 0.0);
  }
  const auto rms = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  };
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf("RMS (median) over %zu frames: pipeline %.2f (%.2f) | gt %.2f (%.2f) | disp+mask %.2f (%.2f) | gt+box %.2f (%.2f) deg\n",
              e_pipe.size(), rms(e_pipe), median(e_pipe), rms(e_gt), median(e_gt), rms(e_disp), median(e_disp), rms(e_box),
              median(e_box));
  // the share of the true turn the estimates miss (frames turning more than 0.5 deg): sum of the
  // signed errors over the sum of the turns, in percent
  const auto share = [&](const std::vector<double>& v) {
    double a = 0, b = 0;
    for (std::size_t i = 0; i < v.size(); ++i) a += v[i], b += turn[i];
    return b > 0 ? 100.0 * a / b : 0.0;
  };
  std::printf("turn bias over %zu turning frames (%% of the true turn): pipeline %+.1f | gt %+.1f | disp+mask %+.1f | gt+box %+.1f | eroded %+.1f\n",
              turn.size(), share(s_pipe), share(s_gt), share(s_disp), share(s_box), share(s_er));
  return 0;
}
