// Benchmark (not a test): multi-motion engine time per call as N and M grow, and
// misclassification on synthetic static + 2-object frames (0.5 px noise, 5 % wrong
// associations). Usage: segmentation_bench [repeats]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/rigid_motion.h"
#include "seg_test_util.h"
#include "synthetic_motion.h"

using namespace dymslam;

namespace {

// A frame with about n correspondences: 70 % static, two objects of 15 % each.
test::SynthFrame makeFrame(int n, std::uint32_t seed) {
  test::SyntheticSequence seq(seed, 0.5);
  seq.addStatic(static_cast<int>(n * 0.7 / 0.6));  // ~60 % of the static points are in view
  test::SynthObject a, b;
  a.id = 1;
  a.points = test::SyntheticSequence::boxPoints(seq.rng(), static_cast<int>(n * 0.15), 0.8);
  a.T_wo0 = test::makePose(0, Eigen::Vector3d(-1.2, 0.3, 5));
  a.velocity = Eigen::Vector3d(0.1, 0, 0.05);
  a.yaw_rate = 0.03;
  b.id = 2;
  b.points = test::SyntheticSequence::boxPoints(seq.rng(), static_cast<int>(n * 0.15), 0.7);
  b.T_wo0 = test::makePose(0.5, Eigen::Vector3d(1.5, 0.2, 6));
  b.velocity = Eigen::Vector3d(-0.12, 0, 0.0);
  seq.addObject(a);
  seq.addObject(b);
  seq.frame(0);
  return seq.frame(1, 0.05);
}

double ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const StereoRig rig = test::devRig();
  std::printf("engine alone (all correspondences clustered, no ego prior): time per call, misclassification\n");
  std::printf("%6s %6s %10s %8s %8s\n", "N", "M", "ms/call", "models", "miscl");
  for (int n : {100, 200, 400, 600, 800}) {
    for (int m : {100, 200, 400, 800}) {
      double t = 0, err = 0;
      std::size_t models = 0;
      int used = 0;
      for (int r = 0; r < reps; ++r) {
        const test::SynthFrame sf = makeFrame(n, 100 + r);
        std::vector<Eigen::Vector3d> pp, pc, ob;
        std::vector<int> gt;
        for (std::size_t i = 0; i < sf.frame.features.size(); ++i) {
          const Feature& f = sf.frame.features[i];
          if (!f.has_prev) continue;
          pp.push_back(f.p_prev);
          pc.push_back(f.p_cur);
          ob.emplace_back(f.kp.pt.x, f.kp.pt.y, f.u_right);
          gt.push_back(sf.gt_label[i]);
        }
        used = static_cast<int>(pp.size());
        RigidMotionFamily fam(rig, pp, pc, ob);
        SegmentationParams sp;
        MultiModelParams p = sp.engineParams(r);
        p.max_points = 100000;
        p.n_hypotheses = m;
        const auto t0 = std::chrono::steady_clock::now();
        const MultiModelResult res = fitMultipleModels(fam, p);
        t += ms(t0);
        err += test::misclassification(gt, res.labels);
        models += res.models.size();
      }
      std::printf("%6d %6d %10.2f %8.1f %8.3f\n", used, m, t / reps, static_cast<double>(models) / reps, err / reps);
    }
  }
  std::printf("\nMotionSegmenter with the camera prior (default settings), time per call, misclassification\n");
  std::printf("%6s %10s %8s %8s\n", "N", "ms/call", "clusters", "miscl");
  for (int n : {100, 200, 400, 600, 800, 1200}) {
    double t = 0, err = 0;
    std::size_t clusters = 0;
    int used = 0;
    for (int r = 0; r < reps; ++r) {
      const test::SynthFrame sf = makeFrame(n, 200 + r);
      MotionSegmenter seg;
      const SegmentationResult res = seg.segment(sf.frame, rig, sf.frame.T_world_camera.inverse());
      t += res.time_ms;
      used = res.n_candidates;
      err += test::misclassification(sf.gt_label, res.labels);
      clusters += res.clusters.size();
    }
    std::printf("%6d %10.2f %8.1f %8.3f\n", used, t / reps, static_cast<double>(clusters) / reps, err / reps);
  }
  return 0;
}
