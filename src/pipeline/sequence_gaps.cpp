#include "pipescan/pipeline/sequence_gaps.h"

namespace pipescan::pipeline {

std::uint64_t SequenceGaps::observe(std::uint64_t sequence) {
  ++received_;
  std::uint64_t skipped = 0;
  if (started_) {
    if (sequence > last_) {
      skipped = sequence - last_ - 1;
      missed_ += skipped;
    } else {
      ++restarts_;
    }
  }
  started_ = true;
  last_ = sequence;
  return skipped;
}

}  // namespace pipescan::pipeline
