#pragma once

// Conversion between DaemonStatus and message Status, shared by the status codec and the control
// reply (which carries a status). Internal to src/wire.

#include <string_view>

#include "pipescan/wire/daemon_status.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire::detail {

/// Fills `message` from `status`, version stamped, within docs/wire.md "Limits" (see
/// encodeStatus).
void toMessage(const DaemonStatus& status, Status& message);

/// The status in `message` as sent; the version is checked by the caller, the limits by
/// checkStatusLimits.
DaemonStatus fromMessage(const Status& message);

/// Throws WireError naming `what` ("status"), the field, its value and the valid range when a
/// field of `status` is outside docs/wire.md "Limits".
void checkStatusLimits(const DaemonStatus& status, std::string_view what);

}  // namespace pipescan::wire::detail
