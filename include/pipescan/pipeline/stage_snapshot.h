#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pipescan/pipeline/stage_table.h"
#include "pipescan/service/stage_heartbeat.h"
#include "pipescan/wire/daemon_status.h"

namespace pipescan::pipeline {

/// One stage as read at one moment: its heartbeat (processed, waiting, dropped, busy time, last
/// progress: the stage's one record of its counters), its row of the stage table and its input
/// queue. What the status messages, the bench and the tests see of a stage. Plain value type.
struct StageSnapshot : service::StageProgress {
  StageId id = StageId::Capture;
  std::string_view name;       ///< kStages' name (static storage).
  std::size_t queueDepth = 0;  ///< Items waiting in the stage's input queue (capture: none).
  std::size_t queueCapacity = 0;
};

/// The stage's counters for a status message (wire message StageCounters): the totals of `now`,
/// and its rates over the `periodS` seconds since `previous` (the same stage's snapshot of the
/// last status, or a default one for the first), its last progress as an age at `nowNs`
/// (CLOCK_MONOTONIC). Pure function.
wire::StageStatus toWireStatus(const StageSnapshot& now, const StageSnapshot& previous,
                               double periodS, std::int64_t nowNs);

}  // namespace pipescan::pipeline
