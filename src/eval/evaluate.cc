#include "dymslam/eval/evaluate.h"

#include <filesystem>

#include "dymslam/eval/association.h"
#include "dymslam/trajectory/euroc.h"

namespace dymslam {

namespace fs = std::filesystem;

Result<EvalReport> evaluateRun(const std::string& gt_dir, const std::string& run_dir,
                               const EvalOptions& opt) {
  if (!fs::is_directory(gt_dir)) return Error{"ground truth directory '" + gt_dir + "' does not exist"};
  EvalReport report;
  report.gt_dir = gt_dir;
  report.run_dir = run_dir;
  SequenceGroundTruth gt;
  if (fs::exists(fs::path(gt_dir) / "poses.txt")) {
    Result<SequenceGroundTruth> g = loadSequenceGroundTruth(gt_dir);
    if (!g) return Error{g.message()};
    gt = std::move(*g);
    report.gt_kind = "sequence";
  } else if (isEurocDir(gt_dir)) {
    Result<Trajectory> c = loadEurocCameraGroundTruth(gt_dir);
    if (!c) return Error{c.message()};
    gt.camera = std::move(*c);
    report.gt_kind = "euroc";
  } else {
    return Error{"'" + gt_dir +
                 "' is neither a sequence ground truth (poses.txt, times.txt) nor EuRoC "
                 "(mav0/state_groundtruth_estimate0/data.csv)"};
  }
  Result<RunOutput> run = loadRunOutput(run_dir);
  if (!run) return Error{run.message()};

  std::vector<double> gtt;
  for (const auto& p : gt.camera) gtt.push_back(p.t);
  const double tol = opt.time_tolerance_s > 0 ? opt.time_tolerance_s : defaultTimeTolerance(gtt);
  report.time_tolerance_s = tol;

  Trajectory gt_cam = gt.camera;
  if (report.gt_kind == "euroc") {
    // The EuRoC ground truth starts before the images: re-anchor it at the
    // first estimated pose's time so both worlds are that camera's frame.
    std::vector<double> et;
    for (const auto& p : run->camera) et.push_back(p.t);
    const auto m = associateByTime(et, gtt, tol);
    if (!m.empty()) {
      const SE3 inv0 = gt_cam[m.front().gt].T.inverse();
      for (auto& p : gt_cam) p.T = inv0 * p.T;
    }
  }
  report.camera = evaluateCamera(run->camera, gt_cam, tol);
  if (report.camera.matched == 0)
    return Error{"no estimated camera pose in '" + run_dir +
                 "/camera_tum.txt' matches a ground-truth "
                 "timestamp within " +
                 std::to_string(tol) + " s"};
  evaluateObjects(gt, *run, opt, tol, &report);
  Status dense = evaluateDense(gt_dir, gt, *run, opt, &report);
  if (!dense) return Error{dense.message()};
  return report;
}

}  // namespace dymslam
