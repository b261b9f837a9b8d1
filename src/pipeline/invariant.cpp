#include "pipeline/invariant.h"

#include <cstdio>
#include <cstdlib>

namespace pipescan::pipeline {

void invariantFailed(const char* condition, const char* why, const char* file, int line) noexcept {
  std::fprintf(stderr, "pipescand: %s:%d: invariant '%s' broken (%s)\n", file, line, condition,
               why);
  std::abort();
}

}  // namespace pipescan::pipeline
