#pragma once

// A private dbus-daemon for one test (its own socket in a temporary directory), and a stand-in
// for systemd's Manager on it that records StartUnit/StopUnit calls.

#include <sys/types.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/temp_dir.h"

struct sd_bus;
struct sd_bus_slot;

namespace pipescan::hardware::testing {

/// Runs /usr/bin/dbus-daemon with a permissive config on a socket of its own; stopped (SIGTERM
/// to the pid it started) on destruction. address() is empty when it could not start.
class PrivateDbus {
 public:
  PrivateDbus();
  ~PrivateDbus();
  PrivateDbus(const PrivateDbus&) = delete;
  PrivateDbus& operator=(const PrivateDbus&) = delete;
  const std::string& address() const { return address_; }

 private:
  pipescan::testing::TempDir dir_{"pipescan-dbus"};
  pid_t pid_ = -1;
  std::string address_;
};

/// Owns org.freedesktop.systemd1 on the bus and serves /org/freedesktop/systemd1 with the
/// Manager methods StartUnit, StopUnit (ss -> o) and GetUnit (s -> o), and the unit's object
/// with the org.freedesktop.systemd1.Unit property ActiveState. Starting makes the unit
/// "active", stopping "inactive". A unit other than `unit` is NoSuchUnit. Serves on its own
/// thread; thread-safe.
class FakeSystemdManager {
 public:
  FakeSystemdManager(const std::string& address, std::string unit);
  ~FakeSystemdManager();
  FakeSystemdManager(const FakeSystemdManager&) = delete;
  FakeSystemdManager& operator=(const FakeSystemdManager&) = delete;

  bool ready() const { return bus_ != nullptr; }
  /// "StartUnit pipescand.service replace", in order.
  std::vector<std::string> calls() const;
  void setState(const std::string& state);
  std::string state() const;
  /// Makes the next StartUnit fail with org.freedesktop.DBus.Error.AccessDenied.
  void denyNextStart() { denyNextStart_ = true; }

  // Handlers (called by sd-bus on the serving thread).
  int onManagerCall(const std::string& method, const std::string& unit, const std::string& mode,
                    std::string& jobOrUnitPath, std::string& errorName);

 private:
  void serve();
  std::string unit_;
  std::string unitPath_;
  sd_bus* bus_ = nullptr;
  sd_bus_slot* managerSlot_ = nullptr;
  sd_bus_slot* unitSlot_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<std::string> calls_;
  std::string state_ = "inactive";
  std::atomic<bool> denyNextStart_{false};
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace pipescan::hardware::testing
