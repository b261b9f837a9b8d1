#pragma once

// The tether's wire format (docs/wire.md): what pipescand publishes on ZeroMQ, answers on its
// control channel and records in MCAP files, as protobuf messages (src/wire/pipescan.proto).
// This umbrella header brings in the whole module.

#include "pipescan/wire/control.h"        // IWYU pragma: export
#include "pipescan/wire/daemon_status.h"  // IWYU pragma: export
#include "pipescan/wire/position_mark.h"  // IWYU pragma: export
#include "pipescan/wire/protocol.h"       // IWYU pragma: export
#include "pipescan/wire/ring_codec.h"     // IWYU pragma: export
#include "pipescan/wire/schema.h"         // IWYU pragma: export
#include "pipescan/wire/wire_error.h"     // IWYU pragma: export
