// Scratch evaluation: runs the tracker over a dev_* sequence and prints ATE,
// rotation errors and per-stage timing. Usage: tracking_eval <sequence_dir> [n_frames] [step]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/core/persistence.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dymslam/core/profiler.h"
#include "dymslam/tracking/tracker.h"
#include "sequence_util.h"

using namespace dymslam;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <sequence_dir> [n_frames] [step]\n", argv[0]);
    return 2;
  }
  cv::setNumThreads(1);
  const std::string dir = argv[1];
  std::vector<SE3> gt;
  if (!test::loadPoses(dir + "/poses.txt", &gt)) {
    std::fprintf(stderr, "cannot read %s/poses.txt\n", dir.c_str());
    return 1;
  }
  int n = static_cast<int>(gt.size());
  if (argc > 2) n = std::min(n, std::atoi(argv[2]));
  const int step = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;  // frame subsampling (faster motion)
  Profiler prof;
  TrackerParams params;
  if (const char* yaml = std::getenv("TRACKER_SETTINGS")) {  // optional OpenCV YAML with Tracker.* keys
    cv::FileStorage fs(yaml, cv::FileStorage::READ);
    const Status s = fs.isOpened() ? params.load(fs.root()) : Status(Error{std::string("cannot open ") + yaml});
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return 1;
    }
  }
  Tracker tracker(test::devRig(), params, &prof);
  std::vector<SE3> est;
  int lost = 0, kfs = 0;
  std::vector<double> cpu_ms;  // thread CPU time per frame (less sensitive to machine load)
  long obj_feats = 0, obj_inliers = 0, total_inliers = 0;
  double sum_inl = 0;
  std::vector<SE3> gt_used;
  for (int i = 0; i < n; i += step) {
    gt_used.push_back(gt[i]);
    StereoFrame f;
    f.index = i;
    f.timestamp = i / 15.0;
    f.left = cv::imread(test::framePath(dir, "image_2", i), cv::IMREAD_COLOR);
    f.right = cv::imread(test::framePath(dir, "image_3", i), cv::IMREAD_COLOR);
    if (const char* keep = std::getenv("STRESS_KEEP")) test::blackenBackground(dir, i, std::atof(keep), gt[i], &f);
    timespec c0, c1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    TrackedFrame t = tracker.track(f);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    cpu_ms.push_back((c1.tv_sec - c0.tv_sec) * 1e3 + (c1.tv_nsec - c0.tv_nsec) * 1e-6);
    // Diagnostics from the ground-truth instance masks: features / inliers on moving objects.
    char mname[64];
    std::snprintf(mname, sizeof(mname), "/masks/%06d.png", i);
    const cv::Mat mask = cv::imread(dir + mname, cv::IMREAD_GRAYSCALE);
    if (!mask.empty()) {
      for (const Feature& ft : t.features) {
        const int m = mask.at<std::uint8_t>(cv::Point(ft.kp.pt));
        if (m == 0 || m == 255) continue;
        ++obj_feats;
        obj_inliers += ft.inlier;
      }
      total_inliers += t.n_inliers;
    }
    est.push_back(t.T_world_camera);
    lost += t.state == TrackingState::kLost;
    kfs += t.is_keyframe;
    sum_inl += t.n_inliers;
    if (std::getenv("VERBOSE")) {
      const SE3 d = gt[i].inverse() * t.T_world_camera;
      std::printf("%3d %-5s kf=%d feats=%zu inl=%d map=%zu err=%.3f m\n", i, toString(t.state), t.is_keyframe,
                  t.features.size(), t.n_inliers, tracker.mapSize(), d.translation().norm());
    }
  }
  n = static_cast<int>(est.size());
  const test::TrajectoryErrors e = test::scoreTrajectory(est, gt_used);
  std::printf("frames=%d lost=%d keyframes=%d mean_inliers=%.0f path=%.2f m\n", n, lost, kfs, sum_inl / n,
              e.path_length_m);
  std::printf("ATE=%.2f cm (%.3f %% of path) rot_rmse=%.3f deg rpe_rot=%.4f deg rpe_trans=%.2f mm\n",
              e.ate_rmse_m * 100, 100 * e.ate_rmse_m / std::max(1e-9, e.path_length_m), e.rot_rmse_deg,
              e.rpe_rot_rmse_deg, e.rpe_trans_rmse_m * 1000);
  std::printf("features on moving objects: %ld, of them pose inliers: %ld (%.2f %% of all inliers)\n", obj_feats,
              obj_inliers, 100.0 * obj_inliers / std::max(1L, total_inliers));
  std::printf("unaligned: ATE=%.2f cm rot_rmse=%.3f deg\n", e.ate_unaligned_m * 100, e.rot_unaligned_deg);
  const StageStats cpu = computeStats(cpu_ms);
  std::printf("track() thread CPU time: median %.2f ms, p95 %.2f ms\n", cpu.median_ms, cpu.p95_ms);
  std::printf("%s", prof.table().c_str());
  return 0;
}
