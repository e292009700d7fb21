// Report plot drawn with OpenCV: left a top-down (x-z) view of the trajectories
// (GT camera, SE(3)-aligned estimate, objects), right the ATE over time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dymslam/core/atomic_file.h"
#include "dymslam/eval/evaluate.h"

namespace dymslam {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kBlue(200, 80, 0), kRed(40, 40, 220);
const cv::Scalar kObj[] = {{0, 150, 0}, {160, 0, 160}, {0, 140, 220}, {150, 150, 0}, {90, 60, 160}};

double niceStep(double range) {
  if (range <= 0) return 1.0;
  const double raw = range / 6.0, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

// Maps data (u, v) into a pixel rectangle.
struct Axes {
  cv::Rect box;
  double u0, u1, v0, v1;
  cv::Point px(double u, double v) const {
    return {box.x + static_cast<int>((u - u0) / (u1 - u0) * box.width),
            box.y + box.height - static_cast<int>((v - v0) / (v1 - v0) * box.height)};
  }
  void draw(cv::Mat& img, const std::string& ulabel, const std::string& vlabel,
            const std::string& title) const {
    const double su = niceStep(u1 - u0), sv = niceStep(v1 - v0);
    for (double u = std::ceil(u0 / su) * su; u <= u1 + 1e-9; u += su) {
      cv::line(img, px(u, v0), px(u, v1), kGrey, 1);
      cv::putText(img, num(u), px(u, v0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack);
    }
    for (double v = std::ceil(v0 / sv) * sv; v <= v1 + 1e-9; v += sv) {
      cv::line(img, px(u0, v), px(u1, v), kGrey, 1);
      cv::putText(img, num(v), px(u0, v) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack);
    }
    cv::rectangle(img, box, kBlack, 1);
    cv::putText(img, ulabel, {box.x + box.width / 2 - 20, box.y + box.height + 38}, cv::FONT_HERSHEY_SIMPLEX,
                0.5, kBlack);
    cv::putText(img, vlabel, {box.x - 50, box.y - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack);
    cv::putText(img, title, {box.x + 60, box.y - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack);
  }
};

void polyline(cv::Mat& img, const Axes& ax, const std::vector<Eigen::Vector3d>& p, const cv::Scalar& col,
              int thick) {
  for (size_t i = 1; i < p.size(); ++i)
    cv::line(img, ax.px(p[i - 1].x(), p[i - 1].z()), ax.px(p[i].x(), p[i].z()), col, thick, cv::LINE_AA);
}

void legend(cv::Mat& img, cv::Point at, const cv::Scalar& col, const std::string& text) {
  cv::line(img, at, at + cv::Point(25, 0), col, 2);
  cv::putText(img, text, at + cv::Point(32, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, kBlack);
}

}  // namespace

Status writeReportPlot(const EvalReport& r, const std::string& path) {
  const int W = 1400, H = 790;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const CameraResult& c = r.camera;

  // Top-down view, equal scale on both axes.
  double x0 = 1e30, x1 = -1e30, z0 = 1e30, z1 = -1e30;
  auto grow = [&](const std::vector<Eigen::Vector3d>& pts) {
    for (const auto& p : pts) {
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      z0 = std::min(z0, p.z()), z1 = std::max(z1, p.z());
    }
  };
  grow(c.gt_pos);
  grow(c.est_pos_aligned);
  for (const auto& o : r.objects) grow(o.gt_pos), grow(o.est_pos);
  if (x0 > x1) x0 = z0 = -1, x1 = z1 = 1;
  const double span = std::max({x1 - x0, z1 - z0, 1e-3}) * 1.1;
  const double xc = 0.5 * (x0 + x1), zc = 0.5 * (z0 + z1);
  Axes top{cv::Rect(80, 60, 580, 580), xc - span / 2, xc + span / 2, zc - span / 2, zc + span / 2};
  top.draw(img, "x [m]", "z [m]", "top-down view (x-z), estimate SE(3)-aligned");
  polyline(img, top, c.gt_pos, kBlack, 2);
  polyline(img, top, c.est_pos_aligned, kBlue, 1);
  int ly = 715;
  legend(img, {80, ly}, kBlack, "camera GT");
  legend(img, {230, ly}, kBlue, "camera estimate");
  for (size_t i = 0; i < r.objects.size(); ++i) {
    const auto& o = r.objects[i];
    const cv::Scalar col = kObj[i % 5];
    polyline(img, top, o.gt_pos, col, 2);
    for (const auto& p : o.est_pos) cv::circle(img, top.px(p.x(), p.z()), 2, col, -1, cv::LINE_AA);
    legend(img, {80 + 260 * static_cast<int>(i % 3), ly + 22 * (1 + static_cast<int>(i / 3))}, col,
           "object " + std::to_string(o.gt_id) + " GT (dots: est)");
  }

  // ATE over time.
  double t0 = 0, t1 = 1, emax = 1e-3;
  if (!c.t.empty()) {
    t0 = c.t.front(), t1 = std::max(c.t.back(), t0 + 1e-3);
    for (double e : c.ate_error_m) emax = std::max(emax, e);
  }
  Axes err{cv::Rect(780, 60, 580, 580), t0, t1, 0.0, emax * 1.1};
  err.draw(img, "time [s]", "error [m]", "camera translation error (SE(3)-aligned ATE)");
  for (size_t i = 1; i < c.t.size(); ++i)
    cv::line(img, err.px(c.t[i - 1], c.ate_error_m[i - 1]), err.px(c.t[i], c.ate_error_m[i]), kRed, 1,
             cv::LINE_AA);

  std::vector<uchar> png;
  if (!cv::imencode(".png", img, png)) return Error{"cannot encode plot '" + path + "'"};
  return writeFileAtomic(path, std::string(png.begin(), png.end()));
}

}  // namespace dymslam
