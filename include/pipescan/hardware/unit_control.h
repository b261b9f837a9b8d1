#pragma once

#include <string>

namespace pipescan::hardware {

/// Starts and stops a service unit (the role interface behind the push button). Bound to one
/// thread.
class UnitControl {
 public:
  virtual ~UnitControl() = default;
  /// The unit's ActiveState ("active", "inactive", "activating", "deactivating", "failed",
  /// "reloading"); "" with `error` set when it cannot be asked.
  virtual std::string activeState(const std::string& unit, std::string& error) = 0;
  /// Queues a start (mode "replace"); false with `error` set.
  virtual bool startUnit(const std::string& unit, std::string& error) = 0;
  /// Queues a stop (mode "replace"); false with `error` set.
  virtual bool stopUnit(const std::string& unit, std::string& error) = 0;
};

}  // namespace pipescan::hardware
