#include "dymslam/pipeline/spsc_queue.h"

namespace dymslam {

const char* toString(QueuePolicy policy) {
  switch (policy) {
    case QueuePolicy::kBlock: return "block";
    case QueuePolicy::kKeepNewest: return "keep_newest";
  }
  return "?";
}

Result<QueuePolicy> parseQueuePolicy(const std::string& text) {
  if (text == "block") return QueuePolicy::kBlock;
  if (text == "keep_newest") return QueuePolicy::kKeepNewest;
  return Error{"unknown queue policy '" + text + "' (expected 'block' or 'keep_newest')"};
}

}  // namespace dymslam
