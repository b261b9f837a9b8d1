#include "pipescan/pipeline/stage_snapshot.h"

namespace pipescan::pipeline {

wire::StageStatus toWireStatus(const StageSnapshot& now, const StageSnapshot& previous,
                               double periodS, std::int64_t nowNs) {
  wire::StageStatus out;
  out.name = now.name;
  out.fps = static_cast<double>(now.processed - previous.processed) / periodS;
  out.busyPct = 100.0 * static_cast<double>(now.busyNs - previous.busyNs) * 1e-9 / periodS;
  out.queueDepth = static_cast<std::uint32_t>(now.queueDepth);
  out.queueCapacity = static_cast<std::uint32_t>(now.queueCapacity);
  out.processed = now.processed;
  out.dropped = now.dropped;
  out.lastProgressAgeS =
      now.lastProgressNs > 0 ? static_cast<double>(nowNs - now.lastProgressNs) * 1e-9 : 0.0;
  return out;
}

}  // namespace pipescan::pipeline
