// The dense stage on a ray-cast stereo scene: a textured box 2 m ahead of a textured wall,
// turning 2° per frame, its features labelled object 1 from the first frame on.
#include "dense_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/dev_rig.h"
#include "common/box_scene.h"
#include "common/temp_dir.h"

namespace dymslam {
namespace {

const StereoRig kRig = test::centredRig(320, 240, 300, 0.12);

SE3 boxPose(int frame) {  // T_camera_object = T_world_object (the camera stays at the origin)
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(frame * 2.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 2.0);
  return T;
}

// The BGR image of the camera at x = cam_x; `object`: where it sees the box (a 0.5 m cube).
cv::Mat render(const SE3& T_co, double cam_x, cv::Mat* object = nullptr) {
  test::BoxScene scene;
  scene.rig = kRig;
  scene.half = Eigen::Vector3d::Constant(0.25);
  cv::Mat bgr;
  cv::cvtColor(scene.render(T_co, cam_x, object), bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// The object is in the results (and its features labelled) from frame `first` on.
FrameMsg frameMsg(int f, int first = 0) {
  FrameMsg m;
  m.index = static_cast<std::uint64_t>(f);
  m.timestamp = f / 15.0;
  cv::Mat object;
  m.left = render(boxPose(f), 0, &object);
  m.right = render(boxPose(f), kRig.baseline);
  auto frame = std::make_shared<TrackedFrame>();
  frame->index = m.index;
  frame->is_keyframe = f % 6 == 0;
  for (int v = 8; v < kRig.height - 8; v += 12)  // "features" on a grid, labelled from the truth
    for (int u = 8; u < kRig.width - 8; u += 12) {
      Feature ft;
      ft.kp.pt = cv::Point2f(static_cast<float>(u), static_cast<float>(v));
      ft.label = f >= first && object.at<std::uint8_t>(v, u) ? 1 : 0;
      frame->features.push_back(ft);
    }
  m.frame = frame;
  auto objects = std::make_shared<ObjectFrameResult>();
  objects->frame_index = m.index;
  ObjectObservation o;
  o.id = 1;
  o.T_world_object = o.T_camera_object = boxPose(f);
  o.first_sight = f == first;
  if (f >= first) objects->objects.push_back(o);
  m.objects = objects;
  return m;
}

// A keyframe in an object's first object_min_age_frames frames adds nothing to its model (its
// first labels come from the few features of a young object); the next keyframe does. With 0
// the first keyframe builds it.
TEST(DenseStage, YoungObjectGetsNoModelFromItsFirstKeyframe) {
  const std::string base = test::uniqueTempDir("dymslam_dense_stage_test");
  auto has_model = [&](int min_age, int frames) {
    const std::string out = base + "/age" + std::to_string(min_age) + "_" + std::to_string(frames);
    std::filesystem::create_directories(out + "/objects/1");
    DenseParams params;
    params.object_min_age_frames = min_age;
    DenseStageOptions opts;
    opts.output_dir = out;
    opts.save_every_keyframes = 0;
    Profiler profiler;
    DenseStage stage(kRig, params, opts, &profiler);
    for (int f = 0; f < frames; ++f) stage.process(frameMsg(f));
    stage.saveMaps();
    return std::filesystem::exists(out + "/objects/1/model.ply");
  };
  EXPECT_FALSE(has_model(4, 6)) << "the keyframe of its first frame built the young object's model";
  EXPECT_TRUE(has_model(4, 7)) << "the keyframe 6 frames on did not";
  EXPECT_TRUE(has_model(0, 1)) << "with 0 the first keyframe builds it (else the test means nothing)";
}

// Off keyframes the masks need no superpixels where no feature votes for an object, or where
// every voted object gets its region from its keyframe mask; an object voted for without a
// keyframe mask yet still gets its region from the votes.
TEST(DenseStage, MasksOffKeyframesWithAndWithoutSuperpixels) {
  const std::string out = test::uniqueTempDir("dymslam_dense_stage_masks");
  std::filesystem::create_directories(out + "/masks");
  DenseParams params;
  params.object_min_age_frames = 0;
  DenseStageOptions opts;
  opts.output_dir = out;
  opts.save_every_keyframes = 0;
  Profiler profiler;
  DenseStage stage(kRig, params, opts, &profiler);
  const int first = 2;  // after keyframe 0, before keyframe 6
  auto iou = [&](int f) {
    const cv::Mat m = cv::imread(out + "/masks/" + std::string(6 - std::to_string(f).size(), '0') + std::to_string(f) + ".png",
                                 cv::IMREAD_UNCHANGED);
    cv::Mat truth;
    render(boxPose(f), 0, &truth);
    const cv::Mat est = m == 1, gt = truth > 0;
    return cv::countNonZero(est & gt) / std::max(1.0, static_cast<double>(cv::countNonZero(est | gt)));
  };
  auto empty = [&](int f) {
    const cv::Mat m = cv::imread(out + "/masks/" + std::string(6 - std::to_string(f).size(), '0') + std::to_string(f) + ".png",
                                 cv::IMREAD_UNCHANGED);
    return !m.empty() && cv::countNonZero(m) == 0;
  };
  for (int f = 0; f < 9; ++f) stage.process(frameMsg(f, first));
  EXPECT_TRUE(empty(1)) << "no object yet: all static";
  EXPECT_GT(iou(first), 0.6) << "voted for, no keyframe mask yet: the votes' superpixels";
  EXPECT_GT(iou(first + 1), 0.6);
  EXPECT_GT(iou(7), 0.7) << "moved from keyframe 6";
  EXPECT_GT(iou(8), 0.7);
}

}  // namespace
}  // namespace dymslam
