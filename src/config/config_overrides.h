#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

namespace pipescan::config {

/// Applies `pipescand --set` overrides to a parsed config `document`, in order (a later one
/// wins). Each is one TOML line "KEY=VALUE": KEY a dotted key (pipeline.queue_depth,
/// cameras.left.controls."Exposure, Auto"), VALUE in TOML syntax (8, "tcp://*:5560", true,
/// { Brightness = 3 }). A dotted key merges into the document's tables; any other value,
/// inline tables included, replaces what the document had. The values keep "--set KEY=VALUE"
/// as their source, so later messages (unknown key, range) name the override. Throws
/// InputError naming the override when it is not one KEY=VALUE line of TOML.
/// Thread-compatible (modifies `document` only).
void applyConfigOverrides(toml::table& document, const std::vector<std::string>& overrides);

}  // namespace pipescan::config
