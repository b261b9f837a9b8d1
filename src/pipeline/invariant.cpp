#include "pipeline/invariant.h"

#include <cstdlib>

#include "pipescan/common/log.h"

namespace pipescan::pipeline {

void invariantFailed(const char* condition, const char* why, const char* file, int line) noexcept {
  // An error is never below a category's level: this line is always written, in one write(2)
  // before the abort, with no allocation on the stage thread that found it.
  PIPESCAN_LOG(Pipeline, Error, "%s:%d: invariant '%s' broken (%s)", file, line, condition, why);
  std::abort();
}

}  // namespace pipescan::pipeline
