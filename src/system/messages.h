// Typed messages between the pipeline stages (internal to the System).
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

// One input frame on its way through tracking -> segmentation -> output / mapping / dense.
// Copies share the heavy data (images, frames), so fan-out is cheap.
struct FrameMsg {
  std::uint64_t index = 0;
  double timestamp = 0;
  bool skipped = false;                        // unreadable input: index/time only
  std::shared_ptr<const TrackedFrame> frame;   // null when skipped; labels set by segmentation
  cv::Mat left, right;                         // the rectified input pair (BGR or gray)
  std::shared_ptr<const ObjectFrameResult> objects;  // null until segmentation ran
};

}  // namespace dymslam
