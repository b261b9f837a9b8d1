#pragma once

#include <memory>
#include <string>

#include "pipescan/hardware/unit_control.h"

struct sd_bus;

namespace pipescan::hardware {

/// UnitControl over systemd's D-Bus API with sd-bus (libsystemd): org.freedesktop.systemd1,
/// /org/freedesktop/systemd1, interface org.freedesktop.systemd1.Manager: StartUnit(ss) and
/// StopUnit(ss) with mode "replace"; the state from GetUnit(s) and the unit object's
/// org.freedesktop.systemd1.Unit ActiveState property (NoSuchUnit means the unit is not loaded:
/// "inactive"). Bound to one thread (an sd_bus connection is).
class SystemdUnitControl final : public UnitControl {
 public:
  /// Connects to the bus at `address` ("unix:path=..."), or to the system bus when empty.
  /// nullptr with `error` saying why.
  static std::unique_ptr<SystemdUnitControl> connect(const std::string& address,
                                                     std::string& error);
  ~SystemdUnitControl() override;
  SystemdUnitControl(const SystemdUnitControl&) = delete;
  SystemdUnitControl& operator=(const SystemdUnitControl&) = delete;

  std::string activeState(const std::string& unit, std::string& error) override;
  bool startUnit(const std::string& unit, std::string& error) override;
  bool stopUnit(const std::string& unit, std::string& error) override;

 private:
  explicit SystemdUnitControl(sd_bus* bus) : bus_(bus) {}
  bool call(const char* method, const std::string& unit, std::string& error);
  sd_bus* bus_;
};

}  // namespace pipescan::hardware
