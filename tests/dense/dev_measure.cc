#include "dev_measure.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dymslam/dense/labeling.h"
#include "dymslam/dense/object_model.h"
#include "dymslam/dense/stereo_depth.h"
#include "dymslam/dense/voxel_map.h"

namespace dymslam::test {
namespace {

// Thread CPU time (the measurement is single-threaded): robust to other load on the machine.
// DYMSLAM_WALL_CLOCK=1 measures wall time instead.
struct Clock {
  using time_point = double;  // ms
  static double now() {
    static const bool wall = std::getenv("DYMSLAM_WALL_CLOCK") != nullptr;
    if (wall) return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
};
double ms(double a, double b) { return b - a; }

std::string file(const std::string& dir, const char* sub, int i, const char* ext) {
  char b[64];
  std::snprintf(b, sizeof(b), "/%s/%06d.%s", sub, i, ext);
  return dir + b;
}

SE3 fromRow(const double* v) {
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  SE3 T = SE3::Identity();
  T.linear() = nearestRotation(m.leftCols<3>());
  T.translation() = m.col(3);
  return T;
}

bool loadRig(const std::string& dir, StereoRig* rig) {
  std::ifstream in(dir + "/calib.txt");
  std::string line;
  double p2[12] = {0}, p3[12] = {0};
  bool g2 = false, g3 = false;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    double* dst = tag == "P2:" ? p2 : tag == "P3:" ? p3 : nullptr;
    if (!dst) continue;
    for (int i = 0; i < 12; ++i) ss >> dst[i];
    (tag == "P2:" ? g2 : g3) = true;
  }
  if (!g2 || !g3) return false;
  rig->fx = p2[0];
  rig->fy = p2[5];
  rig->cx = p2[2];
  rig->cy = p2[6];
  rig->baseline = -p3[3] / p3[0];
  return true;
}

struct GtFrame {
  cv::Mat left, right, mask, depth_m;
};

bool loadFrame(const std::string& dir, int i, GtFrame* f) {
  f->left = cv::imread(file(dir, "image_2", i, "jpg"), cv::IMREAD_COLOR);
  f->right = cv::imread(file(dir, "image_3", i, "jpg"), cv::IMREAD_COLOR);
  f->mask = cv::imread(file(dir, "masks", i, "png"), cv::IMREAD_UNCHANGED);
  const cv::Mat d = cv::imread(file(dir, "depth", i, "png"), cv::IMREAD_UNCHANGED);
  if (f->left.empty() || f->right.empty() || f->mask.empty() || d.empty()) return false;
  d.convertTo(f->depth_m, CV_32F, 1e-3);
  return true;
}

// Simulated segmentation: FAST corners of the left image, labelled from the GT mask.
std::vector<LabelledPoint> simulatedFeatures(const GtFrame& f) {
  cv::Mat gray;
  cv::cvtColor(f.left, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> kps;
  cv::FAST(gray, kps, 15, true);
  cv::KeyPointsFilter::retainBest(kps, 1500);
  std::vector<LabelledPoint> pts;
  for (const cv::KeyPoint& k : kps) {
    const int m = f.mask.at<std::uint8_t>(cvRound(k.pt.y), cvRound(k.pt.x));
    if (m == 255) continue;
    pts.push_back({k.pt, m});
  }
  return pts;
}

struct IoUAcc {
  std::map<int, long> inter, uni;
  void add(const cv::Mat& gt, const cv::Mat& est, const std::vector<int>& ids) {
    for (int id : ids)
      for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x) {
          const int g = gt.at<std::uint8_t>(y, x);
          if (g == 255) continue;
          const bool a = g == id, b = est.at<int>(y, x) == id;
          inter[id] += a && b;
          uni[id] += a || b;
        }
  }
  std::map<int, double> iou() const {
    std::map<int, double> r;
    for (const auto& [id, u] : uni) r[id] = u ? double(inter.at(id)) / u : 0;
    return r;
  }
};

}  // namespace

bool measureDevSequence(const std::string& dir, const DenseParams& params, const DevOptions& opts,
                        DevMeasurement* out, std::string* error) {
  StereoRig rig;
  rig.width = 672;
  rig.height = 376;
  if (!loadRig(dir, &rig)) return *error = dir + "/calib.txt: missing P2/P3", false;
  std::vector<SE3> poses;
  {
    std::ifstream in(dir + "/poses.txt");
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      double v[12];
      for (double& x : v) ss >> x;
      if (ss) poses.push_back(fromRow(v));
    }
  }
  if (poses.empty()) return *error = dir + "/poses.txt: no poses", false;
  std::map<int, std::map<int, SE3>> objects;  // frame -> id -> T_world_object
  {
    std::ifstream in(dir + "/objects.txt");
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ss(line);
      int f, id;
      double v[12];
      ss >> f >> id;
      for (double& x : v) ss >> x;
      if (ss) objects[f][id] = fromRow(v);
    }
  }
  const int n = opts.max_frames > 0 ? std::min<int>(opts.max_frames, poses.size()) : static_cast<int>(poses.size());

  StereoDepth stereo(rig, params);
  StaticVoxelMap map(params);
  // Pass 1: depth per keyframe, static map from GT labels.
  std::map<int, DenseDepth> depth;
  std::map<int, GtFrame> kf;
  long gt_pix = 0, est = 0, good = 0;
  for (int i = 0; i < n; i += opts.keyframe_every) {
    GtFrame f;
    if (!loadFrame(dir, i, &f)) return *error = dir + ": cannot read frame " + std::to_string(i), false;
    KeyframeTiming t;
    t.frame = i;
    const auto t0 = Clock::now();
    Result<DenseDepth> d = stereo.compute(f.left, f.right);
    const auto t1 = Clock::now();
    if (!d.ok()) return *error = d.message(), false;
    t.dense_ms = ms(t0, t1);
    const DisparityAccuracy acc = disparityAccuracy(d->disparity, f.depth_m, rig.bf(), params.num_disparities, f.mask == 255);
    t.disp_share1 = acc.share1();
    t.disp_density = acc.density();
    gt_pix += acc.gt_pixels, est += acc.estimated, good += acc.within_1px;
    const auto t2 = Clock::now();
    map.carve(d->depth, poses[i], rig);
    const auto t3 = Clock::now();
    map.integrate(d->depth, f.left, f.mask, poses[i], rig);
    const auto t4 = Clock::now();
    t.carve_ms = ms(t2, t3);
    t.integrate_ms = ms(t3, t4);
    t.fusion_ms = ms(t2, t4);
    out->keyframes.push_back(t);
    depth[i] = std::move(d.value());
    kf[i] = std::move(f);
  }
  out->disp_density = gt_pix ? double(est) / gt_pix : 0;
  out->disp_share1 = est ? double(good) / est : 0;
  out->static_map = map.cloud();
  out->map_points = out->static_map.size();
  out->map_voxels = map.size();
  out->map_ply_mb = plyBytes(out->static_map.size()) / 1e6;
  out->map_memory_mb = map.memoryBytes() / 1e6;

  // Ghosts and consistency on every gt_every-th GT frame.
  std::vector<GtDepthFrame> gt;
  for (int i = 0; i < n; i += opts.gt_every) {
    GtDepthFrame g;
    g.T_world_camera = poses[i];
    g.depth = cv::imread(file(dir, "depth", i, "png"), cv::IMREAD_UNCHANGED);
    g.mask = cv::imread(file(dir, "masks", i, "png"), cv::IMREAD_UNCHANGED);
    gt.push_back(g);
  }
  out->ghosts = staticMapGhostStats(out->static_map.xyz, gt, rig, 1.0);

  // Pass 2 (twice): simulated segmentation -> superpixel labels, with / without the rule;
  // object models fused from the resulting labels.
  for (int with_rule = 1; with_rule >= 0; --with_rule) {
    DenseParams p = params;
    p.projected_mask_rule = with_rule;
    FrameLabeler labeler(p);
    std::map<int, ObjectModel> models;
    IoUAcc iou;
    std::size_t k = 0;
    for (auto& [i, f] : kf) {
      std::map<int, cv::Mat> masks;
      const std::map<int, SE3>& objs = objects[i];
      if (with_rule)
        for (const auto& [id, m] : models) {
          auto it = objs.find(id);
          if (it == objs.end() || static_cast<int>(m.size()) < p.projected_mask_min_points) continue;
          masks[id] = projectModelMask(m.cloud().xyz, poses[i].inverse() * it->second, rig, p.object_voxel_size,
                                       p.projected_mask_splat, p.projected_mask_close, p.projected_mask_dilate);
        }
      const std::vector<LabelledPoint> pts = simulatedFeatures(f);
      const auto tl = Clock::now();
      Result<FrameLabeler::Output> r = labeler.label(f.left, depth[i].depth, pts, masks);
      const double label_cpu = ms(tl, Clock::now());
      if (!r.ok()) return *error = r.message(), false;
      std::vector<int> ids;
      for (const auto& kv : objs) ids.push_back(kv.first);
      iou.add(f.mask, r->labels, ids);
      const auto t0 = Clock::now();
      for (const auto& [id, T_wo] : objs) {
        auto it = models.try_emplace(id, id, p).first;
        it->second.integrate(depth[i].depth, f.left, r->labels, poses[i], T_wo, rig);
      }
      if (with_rule) {
        // The labeler's own split (wall time) applied to the measured time.
        const double wall = r->slic_ms + r->label_ms;
        out->keyframes[k].slic_ms = wall > 0 ? label_cpu * r->slic_ms / wall : label_cpu;
        out->keyframes[k].label_ms = label_cpu - out->keyframes[k].slic_ms;
        out->keyframes[k].objects_ms = ms(t0, Clock::now());
        out->keyframes[k].fusion_ms += out->keyframes[k].objects_ms;
        out->rule_reverted += r->rule_reverted;
      }
      ++k;
    }
    (with_rule ? out->iou_with_rule : out->iou_without_rule) = iou.iou();
    if (with_rule)
      for (const auto& [id, m] : models) {
        out->model_points[id] = m.size();
        out->models[id] = m.cloud();
      }
  }

  // Non-keyframe labels: colour-only SLIC + vote (timing over a few frames).
  {
    FrameLabeler labeler(params);
    double total = 0;
    int cnt = 0;
    for (int i = 1; i < n && cnt < 10; i += opts.keyframe_every) {
      GtFrame f;
      if (!loadFrame(dir, i, &f)) continue;
      const std::vector<LabelledPoint> pts = simulatedFeatures(f);
      const auto t0 = Clock::now();
      Result<FrameLabeler::Output> r = labeler.label(f.left, cv::Mat(), pts);
      total += ms(t0, Clock::now());
      cnt += r.ok();
    }
    out->nonkf_label_ms = cnt ? total / cnt : 0;
  }
  return true;
}

}  // namespace dymslam::test
