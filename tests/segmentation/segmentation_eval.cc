// Real-data measurement (not a test): runs the Tracker on a dev_* sequence frame by
// frame, segments each frame, tracks objects (labels fed back to the tracker), and
// reports per frame the share of labelled features whose cluster agrees with the
// ground-truth mask at their pixel (clusters mapped to GT ids by majority), the
// segmentation time per call at the N used, and per object the id mapping and the
// position RMSE after the least-squares constant offset.
// Usage: segmentation_eval <sequence_dir> [n_frames] [--quiet]
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <set>
#include <sstream>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../tracking/sequence_util.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/segmentation/rigid_motion.h"
#include "dymslam/tracking/tracker.h"

using namespace dymslam;


int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <sequence_dir> [n_frames] [--quiet]\n", argv[0]);
    return 2;
  }
  cv::setNumThreads(1);
  const std::string dir = argv[1];
  const bool quiet = argc > 3 && std::string(argv[3]) == "--quiet";
  std::vector<SE3> gt;
  if (!test::loadPoses(dir + "/poses.txt", &gt)) {
    std::fprintf(stderr, "cannot read %s/poses.txt\n", dir.c_str());
    return 1;
  }
  const auto gt_objects = test::loadObjectPoses(dir + "/objects.txt");
  int n = static_cast<int>(gt.size());
  if (argc > 2) n = std::min(n, std::atoi(argv[2]));
  const StereoRig rig = test::devRig();
  TrackerParams tp;
  if (const char* k = std::getenv("SEG_NFEAT")) tp.n_features = std::atoi(k);
  if (const char* k = std::getenv("SEG_FASTMIN")) tp.fast_min_threshold = std::atoi(k);
  if (const char* k = std::getenv("SEG_THAM")) tp.temporal_max_hamming = std::atoi(k);
  if (const char* k = std::getenv("SEG_TRATIO")) tp.temporal_ratio = std::atof(k);
  Tracker tracker(rig, tp);
  std::map<long, std::map<int, Eigen::Vector3d>> diag_hist;  // SEG_RESID: track -> frame -> p_cam
  std::vector<SE3> diag_pose;
  std::map<int, std::map<int, std::vector<double>>> diag_res;  // K -> gt -> residuals
  SegmentationParams sp;
  if (const char* k = std::getenv("SEG_BASELINE")) sp.baseline_frames = std::atoi(k);
  if (const char* k = std::getenv("SEG_DRIFT_FRAMES")) sp.drift_frames = std::atoi(k);
  if (const char* k = std::getenv("SEG_DRIFT_Z")) sp.drift_z = std::atof(k);
  if (const char* k = std::getenv("SEG_DRIFT_SIGMA")) sp.drift_sigma_px = std::atof(k);
  if (const char* k = std::getenv("SEG_MIN_CLUSTER")) sp.min_cluster_features = std::atoi(k);
  if (const char* k = std::getenv("SEG_MIN_OBJECT")) sp.min_object_features = std::atoi(k);
  if (const char* k = std::getenv("SEG_THR")) sp.inlier_threshold_px = std::atof(k);
  if (const char* k = std::getenv("SEG_SPLIT")) sp.split_radius_px = std::atof(k);
  if (const char* k = std::getenv("SEG_GROW")) sp.grow_radius_px = std::atof(k);
  if (const char* k = std::getenv("SEG_GROW_MARGIN")) sp.grow_margin_px = std::atof(k);
  if (const char* k = std::getenv("SEG_FIT")) sp.object_fit_px = std::atof(k);
  if (const char* k = std::getenv("SEG_PERSIST")) sp.persist_min_features = std::atoi(k);
  if (const char* k = std::getenv("SEG_SEED")) sp.seed = static_cast<std::uint32_t>(std::atoi(k));
  if (const char* k = std::getenv("SEG_RELOC_MIN")) sp.relocalise_min_inliers = std::atoi(k);
  if (const char* k = std::getenv("SEG_REACQ_GROWTH")) sp.reacquire_growth_m = std::atof(k);
  if (const char* k = std::getenv("SEG_REACQ")) sp.reacquire_radius_m = std::atof(k);
  if (const char* k = std::getenv("SEG_GATE")) sp.depth_gate_m = std::atof(k);
  if (const char* k = std::getenv("SEG_BA")) sp.object_ba_window = std::atoi(k);
  if (const char* k = std::getenv("SEG_BA_ITERS")) sp.object_ba_iterations = std::atoi(k);
  if (const char* k = std::getenv("SEG_ROT_SMOOTH")) sp.rotation_smoothing = std::atof(k);
  if (const char* k = std::getenv("SEG_DISP_W")) sp.disparity_weight = std::atof(k);
  if (const char* k = std::getenv("SEG_PRIOR_ROT")) sp.motion_prior_rot_deg = std::atof(k);
  if (const char* k = std::getenv("SEG_PRIOR_TRANS")) sp.motion_prior_trans_m = std::atof(k);
  if (const char* k = std::getenv("SEG_LONG")) sp.long_baseline_frames = std::atoi(k);
  MotionSegmenter segmenter(sp);
  ObjectTracker objects(sp);
  double sum_agree = 0, sum_labelled = 0, sum_time = 0, max_time = 0;
  long sum_n = 0;
  double sum_obj_ms = 0, max_obj_ms = 0;
  int frames = 0;
  std::map<int, std::map<int, int>> id_votes;  // est id -> gt id -> frames
  std::map<int, std::vector<std::pair<SE3, SE3>>> pose_pairs;  // (est id, gt id) below
  std::map<std::pair<int, int>, std::vector<std::pair<SE3, SE3>>> pairs_by;
  int static_called_object = 0;
  std::map<int, std::vector<double>> oracle_motion_err;  // gt id -> rotation error of its oracle cluster motion (deg)
  std::map<int, std::vector<double>> depth_err;
  std::unordered_map<long, int> track_first;        // SEG_TRACK_AGE: track -> first frame
  std::map<int, std::map<int, long>> track_age;     // gt id -> age -> features at least that old
  std::unordered_map<long, Eigen::Vector3d> gt_depth_prev;  // SEG_GT_DEPTH: track -> previous frame's point  // gt id -> feature disparity errors (px)
  std::map<int, std::array<long, 3>> final_labels;
  std::map<int, std::array<long, 3>> unknown_why;  // gt object -> unknown features: no depth, no previous frame, other
  std::map<int, std::array<long, 2>> depth_share;  // gt id -> features without / with depth
  long static_labelled_object = 0;                 // static features labelled with an object
  long static_labelled_from[2] = {0, 0};           // ... in a moving cluster / added by the tracker
  long static_labelled_persisted = 0;              // ... of an object without a cluster in that frame  // gt object -> features labelled (object, static, unknown)
  for (int i = 0; i < n; ++i) {
    StereoFrame f;
    f.index = i;
    f.timestamp = i / 15.0;
    f.left = cv::imread(test::framePath(dir, "image_2", i), cv::IMREAD_COLOR);
    f.right = cv::imread(test::framePath(dir, "image_3", i), cv::IMREAD_COLOR);
    if (f.left.empty() || f.right.empty()) {
      std::fprintf(stderr, "cannot read frame %d of %s\n", i, dir.c_str());
      return 1;
    }
    TrackedFrame t = tracker.track(f);
    if (std::getenv("SEG_DROP_BOUNDARY")) {  // diagnostic: features on GT boundary pixels lose their depth
      char bn[64];
      std::snprintf(bn, sizeof(bn), "/masks/%06d.png", i);
      const cv::Mat bm = cv::imread(dir + bn, cv::IMREAD_GRAYSCALE);
      for (Feature& ft : t.features)
        if (bm.at<std::uint8_t>(cv::Point(ft.kp.pt)) == 255) {
          ft.depth = -1;
          ft.u_right = -1;
          ft.has_prev = false;
          ft.track_id = -1;
        }
    }
    if (std::getenv("SEG_GT_DEPTH")) {  // diagnostic: feature depths from the ground truth (estimator floor)
      char dn[64];
      std::snprintf(dn, sizeof(dn), "/depth/%06d.png", i);
      const cv::Mat dm = cv::imread(dir + dn, cv::IMREAD_UNCHANGED);
      std::unordered_map<long, Eigen::Vector3d> now;
      for (Feature& ft : t.features) {
        if (!ft.hasDepth()) continue;
        const double z = dm.at<std::uint16_t>(cv::Point(ft.kp.pt)) / 1000.0;
        if (z <= 0) continue;
        ft.depth = static_cast<float>(z);
        ft.p_cur = Eigen::Vector3d((ft.kp.pt.x - rig.cx) / rig.fx * z, (ft.kp.pt.y - rig.cy) / rig.fy * z, z);
        ft.u_right = static_cast<float>(ft.kp.pt.x - rig.fx * rig.baseline / z);
        if (ft.track_id >= 0) {
          now[ft.track_id] = ft.p_cur;
          const auto it = gt_depth_prev.find(ft.track_id);
          if (ft.has_prev && it != gt_depth_prev.end()) ft.p_prev = it->second;
        }
      }
      gt_depth_prev = std::move(now);
    }
    if (std::getenv("SEG_TRACK_AGE")) {  // diagnostic: track ages of the features per GT object
      char mn[64];
      std::snprintf(mn, sizeof(mn), "/masks/%06d.png", i);
      const cv::Mat mm = cv::imread(dir + mn, cv::IMREAD_GRAYSCALE);
      for (const Feature& ft : t.features) {
        if (ft.track_id < 0) continue;
        const int first = track_first.emplace(ft.track_id, i).first->second;
        const int g = mm.at<std::uint8_t>(cv::Point(ft.kp.pt));
        if (g == 255) continue;
        auto& h = track_age[g];
        ++h[0];
        for (int a : {1, 2, 3, 4, 6, 8})
          if (i - first >= a) ++h[a];
      }
    }
    if (std::getenv("SEG_DEPTH_ERR")) {  // diagnostic: disparity error of features per GT object
      char dn[64], mn[64];
      std::snprintf(dn, sizeof(dn), "/depth/%06d.png", i);
      std::snprintf(mn, sizeof(mn), "/masks/%06d.png", i);
      const cv::Mat dm = cv::imread(dir + dn, cv::IMREAD_UNCHANGED), mm = cv::imread(dir + mn, cv::IMREAD_GRAYSCALE);
      for (const Feature& ft : t.features) {
        if (!ft.hasDepth() || dm.empty()) continue;
        const int g = mm.at<std::uint8_t>(cv::Point(ft.kp.pt));
        const double zt = dm.at<std::uint16_t>(cv::Point(ft.kp.pt)) / 1000.0;
        if (g == 255 || zt <= 0) continue;
        depth_err[g].push_back(rig.fx * rig.baseline * (1.0 / ft.depth - 1.0 / zt));
      }
    }
    SegmentationResult seg = segmenter.segment(t, rig);
    char mname[64];
    std::snprintf(mname, sizeof(mname), "/masks/%06d.png", i);
    if (std::getenv("SEG_ORACLE")) {  // clusters from the ground-truth masks (pose estimator floor)
      const cv::Mat gm = cv::imread(dir + mname, cv::IMREAD_GRAYSCALE);
      std::map<int, std::vector<int>> by;
      for (std::size_t k = 0; k < t.features.size(); ++k) {
        const Feature& ft = t.features[k];
        if (!ft.has_prev || !ft.prev_has_depth || !ft.hasDepth() || ft.u_right < 0) continue;
        const int g = gm.at<std::uint8_t>(cv::Point(ft.kp.pt));
        if (g != 255) by[g].push_back(static_cast<int>(k));
      }
      seg.clusters.clear();
      seg.labels.assign(t.features.size(), -1);
      seg.baseline_frames = 1;
      for (auto& [g, fs] : by) {
        if (g != 0 && fs.size() < 6) continue;
        MotionCluster c;
        c.label = static_cast<int>(seg.clusters.size());
        if (g != 0 && seg.clusters.empty()) {
          MotionCluster st;
          st.label = 0;
          seg.clusters.push_back(st);
          c.label = 1;
        }
        std::vector<Eigen::Vector3d> a, b, o;
        for (int k : fs) {
          a.push_back(t.features[k].p_prev);
          b.push_back(t.features[k].p_cur);
          o.emplace_back(t.features[k].kp.pt.x, t.features[k].kp.pt.y, t.features[k].u_right);
        }
        alignPointSets(a, b, &c.T_cur_prev);
        refineStereoMotion(rig, a, o, 2.0, 8, &c.T_cur_prev);
        c.features = fs;
        const auto o1 = gt_objects.find(i), o0 = gt_objects.find(i - 1);
        if (g != 0 && i > 0 && o1 != gt_objects.end() && o0 != gt_objects.end() && o1->second.count(g) && o0->second.count(g)) {
          const SE3 Mg = gt[i].inverse() * o1->second.at(g) * o0->second.at(g).inverse() * gt[i - 1];
          oracle_motion_err[g].push_back(
              Eigen::AngleAxisd(Eigen::Matrix3d(Mg.linear().transpose() * c.T_cur_prev.linear())).angle() * 180.0 / M_PI);
          if (std::getenv("SEG_ORACLE_V")) {
            std::vector<double> rg;
            for (int k : fs) rg.push_back(100 * (Mg * t.features[k].p_prev - t.features[k].p_cur).norm());
            std::sort(rg.begin(), rg.end());
            std::printf("oracle frame %d gt%d: n %zu, rot err %.1f deg, GT-motion 3D residual p50 %.1f p90 %.1f max %.1f cm\n", i, g,
                        fs.size(), oracle_motion_err[g].back(), rg[rg.size() / 2], rg[rg.size() * 9 / 10], rg.back());
          }
        }
        for (int k : fs) seg.labels[k] = c.label;
        seg.clusters.push_back(c);
      }
      seg.has_static = !seg.clusters.empty();
    }
    const auto t_obj0 = std::chrono::steady_clock::now();
    const ObjectFrameResult obj = objects.update(t, seg, rig);
    const double obj_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_obj0).count();
    sum_obj_ms += obj_ms;
    max_obj_ms = std::max(max_obj_ms, obj_ms);
    tracker.setStaticLabels(obj.track_labels);
    char name[64];
    std::snprintf(name, sizeof(name), "/masks/%06d.png", i);
    const cv::Mat mask = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    if (mask.empty()) continue;
    auto gtAt = [&](int k) { return static_cast<int>(mask.at<std::uint8_t>(cv::Point(t.features[k].kp.pt))); };
    if (std::getenv("SEG_RESID")) {
      diag_pose.push_back(t.T_world_camera);
      for (std::size_t k = 0; k < t.features.size(); ++k) {
        const Feature& ft = t.features[k];
        if (ft.track_id < 0 || !ft.hasDepth()) continue;
        auto& h = diag_hist[ft.track_id];
        h[i] = ft.p_cur;
        const int g = gtAt(static_cast<int>(k));
        if (g == 255) continue;
        for (int K : {1, 2, 3, 5, 8}) {
          const auto it = h.find(i - K);
          if (it == h.end()) continue;
          const Eigen::Vector3d p = t.T_world_camera.inverse() * diag_pose[i - K] * it->second;
          const double u = rig.fx * p.x() / p.z() + rig.cx, v = rig.fy * p.y() / p.z() + rig.cy;
          diag_res[K][g].push_back(std::hypot(u - ft.kp.pt.x, v - ft.kp.pt.y));
        }
      }
    }
    // clusters -> GT id by majority
    std::map<int, std::map<int, int>> cl;
    int eligible = 0;
    for (std::size_t k = 0; k < t.features.size(); ++k) {
      const int g = gtAt(static_cast<int>(k));
      if (g == 255 || seg.labels[k] < 0) continue;
      ++cl[seg.labels[k]][g];
    }
    std::map<int, int> cl_gt;
    for (const auto& [c, m] : cl) {
      int best = -1, bn = -1;
      for (const auto& [g, c2] : m)
        if (c2 > bn) {
          bn = c2;
          best = g;
        }
      cl_gt[c] = best;
    }
    int agree = 0, labelled = 0;
    for (std::size_t k = 0; k < t.features.size(); ++k) {
      const int g = gtAt(static_cast<int>(k));
      if (g == 255 || seg.n_candidates == 0) continue;
      if (!(t.features[k].has_prev && t.features[k].prev_has_depth && t.features[k].hasDepth())) continue;
      ++eligible;
      if (seg.labels[k] < 0) continue;
      ++labelled;
      agree += cl_gt[seg.labels[k]] == g;
    }
    for (const ObjectObservation& o : obj.objects) {
      std::map<int, int> m;
      for (int k : o.features) {
        const int g = gtAt(k);
        if (g != 255) ++m[g];
      }
      int best = -1, bn = -1;
      for (const auto& [g, c] : m)
        if (c > bn) {
          bn = c;
          best = g;
        }
      if (best == 0) ++static_called_object;
      if (best <= 0) continue;
      ++id_votes[o.id][best];
      const auto fo = gt_objects.find(i);
      if (fo != gt_objects.end() && fo->second.count(best))
        pairs_by[{o.id, best}].push_back({fo->second.at(best), o.T_world_object});
    }
    for (std::size_t k = 0; k < t.features.size() && k < obj.feature_labels.size(); ++k) {
      const int g = gtAt(static_cast<int>(k));
      const int l = obj.feature_labels[k];
      if (g == 0 && l > 0) {
        ++static_labelled_object;
        static_labelled_from[k < seg.labels.size() && seg.labels[k] > 0 ? 0 : 1]++;
        bool persisted = false;
        for (const ObjectObservation& o : obj.objects) persisted = persisted || (o.id == l && o.persisted);
        static_labelled_persisted += persisted;
      }
      if (g != 255) ++depth_share[g][t.features[k].hasDepth() ? 1 : 0];
      if (g == 0 || g == 255) continue;
      ++final_labels[g][l > 0 ? 0 : l == 0 ? 1 : 2];
      const Feature& ft = t.features[k];
      if (l < 0) ++unknown_why[g][!ft.hasDepth() ? 0 : ft.track_id < 0 || !ft.has_prev ? 1 : 2];
    }
    int on_obj = 0, obj_static = 0;  // candidates on GT objects, and of these labelled static
    int drift_on_obj = 0, drift_total = seg.n_drifting;  // drifting candidates on objects / all
    for (std::size_t k = 0; k < t.features.size(); ++k) {
      const int g = gtAt(static_cast<int>(k));
      if (g == 0 || g == 255 || !(t.features[k].has_prev && t.features[k].prev_has_depth && t.features[k].hasDepth())) continue;
      ++on_obj;
      obj_static += seg.labels[k] == 0;
      drift_on_obj += !seg.drifting.empty() && seg.drifting[k];
    }
    if (std::getenv("SEG_PER_GT")) {  // per GT object: features, 3D-3D candidates, their labels
      std::map<int, std::map<int, int>> lab;  // gt -> label -> count (candidates only)
      std::map<int, std::pair<int, int>> cnt;  // gt -> (features, candidates)
      for (std::size_t k = 0; k < t.features.size(); ++k) {
        const int g = gtAt(static_cast<int>(k));
        if (g == 0 || g == 255) continue;
        ++cnt[g].first;
        const Feature& ft = t.features[k];
        if (std::getenv("SEG_PER_GT_WHY"))
          std::printf("    gt%d f(%.0f,%.0f) prev=%d pdepth=%d depth=%d ur=%.1f lab=%d\n", g, ft.kp.pt.x, ft.kp.pt.y, ft.has_prev,
                      ft.prev_has_depth, ft.hasDepth(), ft.u_right, seg.labels[k]);
        if (!(ft.has_prev && ft.prev_has_depth && ft.hasDepth() && ft.u_right >= 0)) continue;
        ++cnt[g].second;
        ++lab[g][seg.labels[k]];
      }
      std::printf("  f%d", i);
      for (const auto& [g, c] : cnt) {
        std::printf(" | gt%d feats=%d cand=%d labels:", g, c.first, c.second);
        for (const auto& [l, m] : lab[g]) std::printf(" %d:%d", l, m);
      }
      std::printf(" | clusters:");
      for (const MotionCluster& mc : seg.clusters) std::printf(" %d(%zu)", mc.label, mc.features.size());
      std::printf("\n");
    }
    const double share = labelled ? static_cast<double>(agree) / labelled : 0;
    if (seg.n_candidates > 0) {
      ++frames;
      sum_agree += share;
      sum_labelled += eligible ? static_cast<double>(labelled) / eligible : 0;
      sum_time += seg.time_ms;
      max_time = std::max(max_time, seg.time_ms);
      sum_n += seg.n_candidates;
    }
    if (!quiet) {
      std::printf("frame %3d N=%4d clustered=%4d clusters=%zu drifting=%d/%d on_gt_objects=%d of_these_static=%d agree=%.3f labelled=%.3f seg=%.1f ms objects:", i,
                  seg.n_candidates, seg.n_clustered, seg.clusters.size(), drift_on_obj, drift_total, on_obj, obj_static, share,
                  eligible ? static_cast<double>(labelled) / eligible : 0.0, seg.time_ms);
      for (const ObjectObservation& o : obj.objects) {
        std::map<int, int> m;
        for (int k : o.features) ++m[gtAt(k)];
        std::printf(" %d(%d%s%s t=%.2f,%.2f,%.2f gt:", o.id, o.n_inliers, o.persisted ? " P" : "", o.reacquired ? " R" : "",
                    o.T_world_object.translation().x(), o.T_world_object.translation().y(), o.T_world_object.translation().z());
        for (const auto& [g, c] : m) std::printf("%d:%d,", g, c);
        std::printf(")");
      }
      std::printf("\n");
    }
  }
  std::printf("\n%s: %d frames, mean N %.0f, mean agreement %.3f, mean labelled share %.3f, "
              "segmentation %.1f ms mean / %.1f ms max per call\n",
              dir.c_str(), frames, frames ? static_cast<double>(sum_n) / frames : 0.0, frames ? sum_agree / frames : 0.0,
              frames ? sum_labelled / frames : 0.0, frames ? sum_time / frames : 0.0, max_time);
  for (auto& [K, m] : diag_res)
    for (auto& [g, v] : m) {
      std::sort(v.begin(), v.end());
      auto q = [&](double a) { return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(a * v.size()))]; };
      std::printf("resid K=%d gt%d n=%zu p10 %.2f p50 %.2f p90 %.2f p95 %.2f p99 %.2f\n", K, g, v.size(), q(0.1), q(0.5), q(0.9), q(0.95), q(0.99));
    }
  for (const auto& [g, h] : track_age) {
    std::printf("track ages gt%d (%ld features):", g, h.at(0));
    for (const auto& [a, n] : h)
      if (a > 0) std::printf(" >=%d: %.2f", a, static_cast<double>(n) / h.at(0));
    std::printf("\n");
  }
  for (auto& [g, v] : oracle_motion_err) {
    std::sort(v.begin(), v.end());
    std::printf("oracle cluster motion rotation error gt%d: median %.2f p90 %.2f deg\n", g, v[v.size() / 2], v[v.size() * 9 / 10]);
  }
  for (auto& [g, v] : depth_err) {
    std::sort(v.begin(), v.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
    double m = 0;
    for (double x : v) m += x;
    std::printf("disparity error gt%d: n %zu mean %+.3f |e| p50 %.3f p90 %.3f p99 %.3f px\n", g, v.size(), m / v.size(),
                std::abs(v[v.size() / 2]), std::abs(v[v.size() * 9 / 10]), std::abs(v[v.size() * 99 / 100]));
  }
  std::printf("object tracking %.1f ms mean / %.1f ms max per frame\n", n ? sum_obj_ms / n : 0.0, max_obj_ms);
  for (const auto& [g, c] : final_labels)
    std::printf("features on gt%d: %ld object-labelled, %ld static, %ld unknown (%ld without depth, %ld new, %ld other)\n", g,
                c[0], c[1], c[2], unknown_why[g][0], unknown_why[g][1], unknown_why[g][2]);
  for (const auto& [g, c] : depth_share)
    std::printf("gt%d: %.2f of %ld features have stereo depth\n", g, static_cast<double>(c[1]) / (c[0] + c[1]), c[0] + c[1]);
  std::printf("static features labelled with an object: %ld (%ld in a moving cluster, %ld added by the tracker; %ld of persisted objects)\n",
              static_labelled_object, static_labelled_from[0], static_labelled_from[1], static_labelled_persisted);
  std::printf("objects whose features are mostly static: %d object-frames\n", static_called_object);
  for (const auto& [id, m] : id_votes) {
    std::printf("est object %d:", id);
    for (const auto& [g, c] : m) std::printf(" gt%d x%d", g, c);
    std::printf("\n");
  }
  for (const auto& [key, pairs] : pairs_by) {
    if (pairs.size() < 3) continue;
    Eigen::Matrix3d Rs = Eigen::Matrix3d::Zero();
    Eigen::Vector3d ts = Eigen::Vector3d::Zero();
    for (const auto& [g, e] : pairs) {
      Rs += g.linear().transpose() * e.linear();
      ts += g.linear().transpose() * (e.translation() - g.translation());
    }
    SE3 X = SE3::Identity();
    X.linear() = nearestRotation(Rs);
    X.translation() = ts / static_cast<double>(pairs.size());
    double se = 0;
    double sr = 0;
    for (const auto& [g, e] : pairs) {
      se += ((g * X).translation() - e.translation()).squaredNorm();
      const double a = Eigen::AngleAxisd(Eigen::Matrix3d((g.linear() * X.linear()).transpose() * e.linear())).angle() * 180.0 / M_PI;
      sr += a * a;
    }
    std::vector<double> inc;  // per-frame rotation error of the motion between consecutive estimates
    for (std::size_t k = 1; k < pairs.size(); ++k) {
      const Eigen::Matrix3d Me = pairs[k].second.linear() * pairs[k - 1].second.linear().transpose();
      const Eigen::Matrix3d Mg = pairs[k].first.linear() * pairs[k - 1].first.linear().transpose();
      inc.push_back(Eigen::AngleAxisd(Eigen::Matrix3d(Mg.transpose() * Me)).angle() * 180.0 / M_PI);
    }
    std::sort(inc.begin(), inc.end());
    std::printf("est %d ~ gt %d: %zu frames, position RMSE %.3f m, rotation RMSE %.1f deg, motion rotation error median %.1f deg\n",
                key.first, key.second, pairs.size(), std::sqrt(se / pairs.size()), std::sqrt(sr / pairs.size()),
                inc.empty() ? 0.0 : inc[inc.size() / 2]);
    if (std::getenv("SEG_POSE_ERR")) {
      std::printf("  errors (cm):");
      for (const auto& [g, e] : pairs) std::printf(" %.0f", 100 * ((g * X).translation() - e.translation()).norm());
      std::printf("\n  rotation increments est/gt (deg):");
      for (std::size_t k = 1; k < pairs.size(); ++k) {
        const auto& [g0, e0] = pairs[k - 1];
        const auto& [g1, e1] = pairs[k];
        std::printf(" %.1f/%.1f", Eigen::AngleAxisd(Eigen::Matrix3d(e1.linear() * e0.linear().transpose())).angle() * 57.3,
                    Eigen::AngleAxisd(Eigen::Matrix3d(g1.linear() * g0.linear().transpose())).angle() * 57.3);
      }
      std::printf("\n");
      FILE* fp = std::fopen(("/tmp/pose_" + std::to_string(key.first) + "_" + std::to_string(key.second) + ".txt").c_str(), "w");
      for (const auto& [g, e] : pairs) {
        const Eigen::Vector3d a = (g * X).translation(), b = e.translation();
        const Eigen::AngleAxisd rg(g.linear() * pairs.front().first.linear().transpose()), re(e.linear() * pairs.front().second.linear().transpose());
        const Eigen::Vector3d pk = g.linear().transpose() * (e.translation() - g.translation());
        std::fprintf(fp, "%f %f %f %f %f %f %.2f %.2f %.3f %.3f %.3f\n", a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), rg.angle() * 57.3,
                     re.angle() * 57.3, pk.x(), pk.y(), pk.z());
      }
      std::fclose(fp);
    }
  }
  return 0;
}
