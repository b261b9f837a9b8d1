#pragma once

// Conversion between DaemonStatus and message Status, shared by the status codec and the control
// reply (which carries a status). Internal to src/wire.

#include "pipescan/wire/daemon_status.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire::detail {

/// Fills `message` from `status`, version stamped.
void toMessage(const DaemonStatus& status, Status& message);

/// The status in `message`; the version is checked by the caller.
DaemonStatus fromMessage(const Status& message);

}  // namespace pipescan::wire::detail
