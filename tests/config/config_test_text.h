#pragma once

#include <string>

#include "pipescan/config/daemon_config.h"

namespace pipescan::config::testing {

/// A config that sets every key the parser knows to a value other than its default.
extern const char* const kEveryKeyToml;

/// parseDaemonConfig(text) as "test.toml" in /base.
DaemonConfig parseTestConfig(const std::string& text,
                             const std::vector<std::string>& overrides = {});

/// The InputError message parseTestConfig(text, overrides) throws ("" when it throws none).
std::string configError(const std::string& text, const std::vector<std::string>& overrides = {});

}  // namespace pipescan::config::testing
