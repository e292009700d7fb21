#include "dymslam/dense/boundary_refine.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace dymslam {

cv::Mat fillDepthFromBackground(const cv::Mat& depth, const cv::Rect& roi, int search) {
  cv::Mat out = depth(roi).clone();
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const float* z = depth.ptr<float>(y);
    float* o = out.ptr<float>(y - roi.y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      if (z[x] > 0) continue;
      float left = 0, right = 0;
      for (int d = 1; d <= search && x - d >= 0; ++d)
        if (z[x - d] > 0) {
          left = z[x - d];
          break;
        }
      for (int d = 1; d <= search && x + d < depth.cols; ++d)
        if (z[x + d] > 0) {
          right = z[x + d];
          break;
        }
      o[x - roi.x] = std::max(left, right);  // a pixel one camera does not see lies behind
    }
  }
  return out;
}

namespace {

struct Projection {
  Eigen::Matrix3f R;
  Eigen::Vector3f t;
};

Projection projection(const SE3& T) { return {T.linear().cast<float>(), T.translation().cast<float>()}; }

// Mean truncated |D(d) - mean D| over the patch, D(d) = I_cur(x+d) - I_prev(q+d) (bilinear in
// prev, one set of weights for the whole patch; r <= 5); -1 when part of the patch leaves an image.
float patchCost(const cv::Mat& cur, const cv::Mat& prev, int x, int y, float qu, float qv, int r, float truncate) {
  if (x - r < 0 || y - r < 0 || x + r >= cur.cols || y + r >= cur.rows) return -1;
  const float u0 = qu - r, v0 = qv - r;
  if (!(u0 >= 0 && v0 >= 0 && qu + r < prev.cols - 1 && qv + r < prev.rows - 1)) return -1;
  const int ix = static_cast<int>(u0), iy = static_cast<int>(v0);
  const float a = u0 - ix, b = v0 - iy;
  const float w00 = (1 - a) * (1 - b), w01 = a * (1 - b), w10 = (1 - a) * b, w11 = a * b;
  // The differences with the patch's mean difference taken out: a shadow or shading that
  // moved with an object changes the brightness of a static surface, not its texture.
  const int side = 2 * r + 1, n = side * side;
  float diff[11 * 11];
  float mean = 0;
  for (int dy = 0; dy < side; ++dy) {
    const float* c = cur.ptr<float>(y - r + dy) + (x - r);
    const float* p0 = prev.ptr<float>(iy + dy) + ix;
    const float* p1 = prev.ptr<float>(iy + dy + 1) + ix;
    for (int dx = 0; dx < side; ++dx) {
      const float v = w00 * p0[dx] + w01 * p0[dx + 1] + w10 * p1[dx] + w11 * p1[dx + 1];
      diff[dy * side + dx] = c[dx] - v;
      mean += c[dx] - v;
    }
  }
  mean /= static_cast<float>(n);
  float sum = 0;
  for (int i = 0; i < n; ++i) sum += std::min(truncate, std::abs(diff[i] - mean));
  return sum / static_cast<float>(n);
}

bool project(const Projection& P, const Eigen::Vector3f& p, const StereoRig& rig, float* u, float* v) {
  const Eigen::Vector3f q = P.R * p + P.t;
  if (q.z() < 0.05f) return false;
  *u = static_cast<float>(rig.fx) * q.x() / q.z() + static_cast<float>(rig.cx);
  *v = static_cast<float>(rig.fy) * q.y() / q.z() + static_cast<float>(rig.cy);
  return true;
}

// The evidence of one object's pixels: per view, the log ratio of the static and the object
// patch costs (positive: the object's motion explains the pixel better), clipped to +-2.
struct Evidence {
  cv::Mat log_ratio;  // CV_32F, roi: the sum over the views with a say
  cv::Mat weight;     // CV_32F, roi: how many views had a say
};

// (only at the roi's pixels set in `needed`, CV_8U)
void addEvidence(const cv::Mat& cur, const cv::Mat& prev, const cv::Mat& z, const cv::Rect& roi, const cv::Mat& needed,
                 const cv::Mat& labels, int label, const StereoRig& rig, const Projection& still,
                 const Projection& moving, const BoundaryRefineOptions& opt, Evidence* e) {
  const int r = std::clamp(opt.patch_radius, 0, 5);
  const float fx = static_cast<float>(rig.fx), fy = static_cast<float>(rig.fy);
  const float cx = static_cast<float>(rig.cx), cy = static_cast<float>(rig.cy);
  for (int y = 0; y < roi.height; ++y) {
    const float* zz = z.ptr<float>(y);
    const int* l = labels.ptr<int>(y + roi.y);
    const std::uint8_t* nd = needed.ptr<std::uint8_t>(y);
    float* lr = e->log_ratio.ptr<float>(y);
    float* w = e->weight.ptr<float>(y);
    for (int x = 0; x < roi.width; ++x) {
      const int X = x + roi.x, Y = y + roi.y;
      if (!nd[x] || !(zz[x] > 0) || (l[X] != 0 && l[X] != label)) continue;
      const Eigen::Vector3f p((X - cx) * zz[x] / fx, (Y - cy) * zz[x] / fy, zz[x]);
      float us, vs, uo, vo;
      if (!project(still, p, rig, &us, &vs) || !project(moving, p, rig, &uo, &vo)) continue;
      if (std::hypot(us - uo, vs - vo) < opt.min_flow_px) continue;  // the motions agree here
      const float cs = patchCost(cur, prev, X, Y, us, vs, r, opt.truncate);
      const float co = patchCost(cur, prev, X, Y, uo, vo, r, opt.truncate);
      if (cs < 0 || co < 0 || std::min(cs, co) > opt.max_cost) continue;
      lr[x] += std::clamp(std::log((cs + 1.0f) / (co + 1.0f)), -2.0f, 2.0f);
      w[x] += 1;
    }
  }
}

// The pixels of the band (roi coordinates) that the evidence, averaged over the support
// window with colour and inverse-depth likeness weights, moves: to `label` or to 0.
std::vector<std::pair<cv::Point, int>> decideBand(const cv::Mat& bgr, const cv::Rect& roi, const cv::Mat& band,
                                                  const cv::Mat& z, const Evidence& ev, const cv::Mat& labels,
                                                  int label, const BoundaryRefineOptions& opt) {
  const int R = std::max(0, opt.support_radius);
  cv::Mat colour = bgr(roi);
  if (colour.channels() == 1) cv::cvtColor(colour, colour, cv::COLOR_GRAY2BGR);
  colour.convertTo(colour, CV_32FC3);
  // The window's offsets and spatial weights.
  struct Tap {
    int dx, dy;
    float w;
  };
  std::vector<Tap> taps;
  const int step = R >= 4 ? 2 : 1, R2 = (R / step) * step;
  const float ss = 2.0f * std::pow(std::max(1.0f, R / 1.5f), 2.0f);
  for (int dy = -R2; dy <= R2; dy += step)
    for (int dx = -R2; dx <= R2; dx += step) taps.push_back({dx, dy, std::exp(-(dx * dx + dy * dy) / ss)});
  // exp(-|dBGR|^2 / 2 s_c^2) by |dBGR|^2 / 8 (the square distance of 8-bit colours is at most 3 * 255^2)
  const float sc = static_cast<float>(2 * opt.sigma_colour * opt.sigma_colour);
  std::vector<float> colour_weight(3 * 255 * 255 / 8 + 2);
  for (std::size_t i = 0; i < colour_weight.size(); ++i) colour_weight[i] = std::exp(-8.0f * static_cast<float>(i) / sc);
  const float sd = static_cast<float>(2 * opt.sigma_inv_depth * opt.sigma_inv_depth);
  std::vector<std::pair<cv::Point, int>> moves;  // decided on the labels as they were
  for (int y = 0; y < roi.height; ++y) {
    const std::uint8_t* bd = band.ptr<std::uint8_t>(y);
    const int* l = labels.ptr<int>(y + roi.y) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (!bd[x] || (l[x] != 0 && l[x] != label)) continue;
      const cv::Vec3f c0 = colour.at<cv::Vec3f>(y, x);
      const float z0 = z.at<float>(y, x), iz0 = z0 > 0 ? 1.0f / z0 : 0.0f;
      double num = 0, den = 0;
      for (const Tap& t : taps) {
        const int xx = x + t.dx, yy = y + t.dy;
        if (xx < 0 || yy < 0 || xx >= roi.width || yy >= roi.height) continue;
        const float wq = ev.weight.at<float>(yy, xx);
        if (wq <= 0) continue;
        const cv::Vec3f d = colour.at<cv::Vec3f>(yy, xx) - c0;
        const float zq = z.at<float>(yy, xx);
        const float di = z0 > 0 ? 1.0f / zq - iz0 : 0.0f;  // zq > 0 where there is evidence
        const float w =
            t.w * colour_weight[std::min(colour_weight.size() - 1, static_cast<std::size_t>(d.dot(d) / 8.0f))] *
            std::exp(-di * di / sd);
        num += w * ev.log_ratio.at<float>(yy, xx);
        den += w * wq;
      }
      if (den < 1e-3) continue;
      const double a = num / den;
      if (a > opt.min_evidence && l[x] == 0) moves.push_back({{x, y}, label});
      if (a < -opt.min_evidence && l[x] == label) moves.push_back({{x, y}, 0});
    }
  }
  return moves;
}

}  // namespace

int refineOutlineByMotion(const cv::Mat& bgr, const cv::Mat& cur, const cv::Mat& depth, const StereoRig& rig, int label,
                          const std::vector<OutlineView>& views, const BoundaryRefineOptions& opt, cv::Mat* labels) {
  if (views.empty() || label == 0 || depth.empty() || labels->type() != CV_32S || bgr.size() != labels->size() ||
      bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1) || depth.size() != labels->size() ||
      cur.size() != labels->size() || cur.type() != CV_32F || depth.type() != CV_32F)
    return 0;
  for (const OutlineView& v : views)
    if (v.grey_prev.size() != labels->size() || v.grey_prev.type() != CV_32F) return 0;
  const cv::Mat mine = *labels == label;
  const cv::Rect box = cv::boundingRect(mine);
  if (box.empty()) return 0;
  const int b = std::max(1, opt.band_px), R = std::max(0, opt.support_radius);
  const cv::Rect image(0, 0, labels->cols, labels->rows);
  const int m = b + R;
  const cv::Rect roi = cv::Rect(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m) & image;
  // The pixels within r of the outline, either side.
  auto ring = [&](int r) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::Mat grown, shrunk;
    cv::dilate(mine(roi), grown, kernel);
    cv::erode(mine(roi), shrunk, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    return cv::Mat(grown & ~shrunk);
  };
  const cv::Mat band = ring(b);
  const cv::Mat needed = ring(m);  // evidence is needed within the support window of the band only
  const cv::Mat z = fillDepthFromBackground(depth, roi, opt.fill_search_px);
  Evidence ev{cv::Mat::zeros(roi.size(), CV_32F), cv::Mat::zeros(roi.size(), CV_32F)};
  for (const OutlineView& v : views)
    addEvidence(cur, v.grey_prev, z, roi, needed, *labels, label, rig, projection(v.T_static), projection(v.T_object), opt,
                &ev);
  const std::vector<std::pair<cv::Point, int>> moves = decideBand(bgr, roi, band, z, ev, *labels, label, opt);
  for (const auto& [p, to] : moves) labels->at<int>(p.y + roi.y, p.x + roi.x) = to;
  return static_cast<int>(moves.size());
}

double meanMotionApart(const cv::Mat& mask, const cv::Mat& depth, const StereoRig& rig, const SE3& a, const SE3& b,
                       int stride) {
  if (mask.size() != depth.size() || mask.type() != CV_8U || depth.type() != CV_32F) return 0;
  const Projection pa = projection(a), pb = projection(b);
  const float fx = static_cast<float>(rig.fx), fy = static_cast<float>(rig.fy);
  const float cx = static_cast<float>(rig.cx), cy = static_cast<float>(rig.cy);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < mask.rows; y += std::max(1, stride))
    for (int x = 0; x < mask.cols; x += std::max(1, stride)) {
      const float z = depth.at<float>(y, x);
      if (!mask.at<std::uint8_t>(y, x) || !(z > 0)) continue;
      const Eigen::Vector3f p((x - cx) * z / fx, (y - cy) * z / fy, z);
      float ua, va, ub, vb;
      if (!project(pa, p, rig, &ua, &va) || !project(pb, p, rig, &ub, &vb)) continue;
      sum += std::hypot(ua - ub, va - vb);
      ++n;
    }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace dymslam
