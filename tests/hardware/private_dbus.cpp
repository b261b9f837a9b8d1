#include "private_dbus.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <systemd/sd-bus.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>

namespace pipescan::hardware::testing {

PrivateDbus::PrivateDbus() {
  const std::string socket = (dir_.path() / "bus").string();
  const std::string config = (dir_.path() / "bus.conf").string();
  std::ofstream(config)
      << R"(<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>session</type>
  <listen>unix:path=)"
      << socket << R"(</listen>
  <policy context="default">
    <allow send_destination="*" eavesdrop="true"/>
    <allow eavesdrop="true"/>
    <allow own="*"/>
  </policy>
</busconfig>
)";
  int pipeFds[2];
  if (pipe(pipeFds) != 0) return;
  pid_ = fork();
  if (pid_ == 0) {
    dup2(pipeFds[1], 1);
    close(pipeFds[0]);
    // Its warnings (it cannot raise its fd limit in a container) are no test output.
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, 2);
    const std::string configArgument = "--config-file=" + config;
    execl("/usr/bin/dbus-daemon", "dbus-daemon", configArgument.c_str(), "--nofork",
          "--print-address=1", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipeFds[1]);
  if (pid_ < 0) {
    close(pipeFds[0]);
    return;
  }
  std::string line;
  char c;
  while (read(pipeFds[0], &c, 1) == 1 && c != '\n') line += c;
  close(pipeFds[0]);
  address_ = line;
}

PrivateDbus::~PrivateDbus() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

namespace {

int managerMethod(sd_bus_message* message, void* userdata, sd_bus_error* error) {
  auto* manager = static_cast<FakeSystemdManager*>(userdata);
  const std::string method = sd_bus_message_get_member(message);
  const char* unit = nullptr;
  const char* mode = "";
  int code = method == "GetUnit" ? sd_bus_message_read(message, "s", &unit)
                                 : sd_bus_message_read(message, "ss", &unit, &mode);
  if (code < 0) return code;
  std::string path, errorName;
  manager->onManagerCall(method, unit, mode, path, errorName);
  if (!errorName.empty()) return sd_bus_error_set(error, errorName.c_str(), "refused by the fake");
  return sd_bus_reply_method_return(message, "o", path.c_str());
}

int activeStateProperty(sd_bus*, const char*, const char*, const char*, sd_bus_message* reply,
                        void* userdata, sd_bus_error*) {
  auto* manager = static_cast<FakeSystemdManager*>(userdata);
  return sd_bus_message_append(reply, "s", manager->state().c_str());
}

const sd_bus_vtable kManagerVtable[] = {
    SD_BUS_VTABLE_START(0),
    SD_BUS_METHOD("StartUnit", "ss", "o", managerMethod, SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD("StopUnit", "ss", "o", managerMethod, SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD("GetUnit", "s", "o", managerMethod, SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_VTABLE_END,
};

const sd_bus_vtable kUnitVtable[] = {
    SD_BUS_VTABLE_START(0),
    SD_BUS_PROPERTY("ActiveState", "s", activeStateProperty, 0, 0),
    SD_BUS_VTABLE_END,
};

}  // namespace

FakeSystemdManager::FakeSystemdManager(const std::string& address, std::string unit)
    : unit_(std::move(unit)), unitPath_("/org/freedesktop/systemd1/unit/pipescand_2eservice") {
  sd_bus* bus = nullptr;
  if (sd_bus_new(&bus) < 0) return;
  if (sd_bus_set_address(bus, address.c_str()) < 0 || sd_bus_set_bus_client(bus, 1) < 0 ||
      sd_bus_start(bus) < 0 ||
      sd_bus_add_object_vtable(bus, &managerSlot_, "/org/freedesktop/systemd1",
                               "org.freedesktop.systemd1.Manager", kManagerVtable, this) < 0 ||
      sd_bus_add_object_vtable(bus, &unitSlot_, unitPath_.c_str(), "org.freedesktop.systemd1.Unit",
                               kUnitVtable, this) < 0 ||
      sd_bus_request_name(bus, "org.freedesktop.systemd1", 0) < 0) {
    sd_bus_unref(bus);
    return;
  }
  bus_ = bus;
  thread_ = std::thread([this] { serve(); });
}

FakeSystemdManager::~FakeSystemdManager() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
  sd_bus_slot_unref(managerSlot_);
  sd_bus_slot_unref(unitSlot_);
  if (bus_) sd_bus_flush_close_unref(bus_);
}

void FakeSystemdManager::serve() {
  while (running_) {
    const int processed = sd_bus_process(bus_, nullptr);
    if (processed < 0) break;
    if (processed > 0) continue;
    sd_bus_wait(bus_, 20'000);  // 20 ms: notices running_ going false promptly
  }
}

int FakeSystemdManager::onManagerCall(const std::string& method, const std::string& unit,
                                      const std::string& mode, std::string& path,
                                      std::string& errorName) {
  std::lock_guard lock(mutex_);
  if (method == "GetUnit") {
    if (unit != unit_) {
      errorName = "org.freedesktop.systemd1.NoSuchUnit";
      return 0;
    }
    path = unitPath_;
    return 0;
  }
  calls_.push_back(method + " " + unit + " " + mode);
  if (method == "StartUnit" && denyNextStart_.exchange(false)) {
    errorName = SD_BUS_ERROR_ACCESS_DENIED;
    return 0;
  }
  if (unit == unit_) state_ = method == "StartUnit" ? "active" : "inactive";
  path = "/org/freedesktop/systemd1/job/" + std::to_string(calls_.size());
  return 0;
}

std::vector<std::string> FakeSystemdManager::calls() const {
  std::lock_guard lock(mutex_);
  return calls_;
}

void FakeSystemdManager::setState(const std::string& state) {
  std::lock_guard lock(mutex_);
  state_ = state;
}

std::string FakeSystemdManager::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

}  // namespace pipescan::hardware::testing
