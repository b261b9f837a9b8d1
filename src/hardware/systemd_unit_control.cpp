#include "pipescan/hardware/systemd_unit_control.h"

#include <systemd/sd-bus.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace pipescan::hardware {

namespace {

constexpr const char* kService = "org.freedesktop.systemd1";
constexpr const char* kManagerPath = "/org/freedesktop/systemd1";
constexpr const char* kManager = "org.freedesktop.systemd1.Manager";
constexpr const char* kUnit = "org.freedesktop.systemd1.Unit";

std::string describe(const sd_bus_error& error, int code) {
  if (error.message != nullptr) {
    return std::string(error.message) + (error.name ? std::string(" (") + error.name + ")" : "");
  }
  return std::strerror(-code);
}

}  // namespace

std::unique_ptr<SystemdUnitControl> SystemdUnitControl::connect(const std::string& address,
                                                                std::string& error) {
  sd_bus* bus = nullptr;
  int code;
  if (address.empty()) {
    code = sd_bus_open_system(&bus);
  } else {
    code = sd_bus_new(&bus);
    if (code >= 0) code = sd_bus_set_address(bus, address.c_str());
    if (code >= 0) code = sd_bus_set_bus_client(bus, 1);
    if (code >= 0) code = sd_bus_start(bus);
  }
  if (code < 0) {
    if (bus) sd_bus_unref(bus);
    error = "cannot connect to " + (address.empty() ? std::string("the system bus") : address) +
            ": " + std::strerror(-code) + " (is dbus running?)";
    return nullptr;
  }
  return std::unique_ptr<SystemdUnitControl>(new SystemdUnitControl(bus));
}

SystemdUnitControl::~SystemdUnitControl() {
  sd_bus_flush_close_unref(bus_);
}

bool SystemdUnitControl::call(const char* method, const std::string& unit, std::string& error) {
  sd_bus_error busError = SD_BUS_ERROR_NULL;
  sd_bus_message* reply = nullptr;
  const int code = sd_bus_call_method(bus_, kService, kManagerPath, kManager, method, &busError,
                                      &reply, "ss", unit.c_str(), "replace");
  if (code < 0) {
    error = std::string(method) + " " + unit + " failed: " + describe(busError, code) +
            (sd_bus_error_has_name(&busError, SD_BUS_ERROR_ACCESS_DENIED)
                 ? " - the button service needs the polkit rule or to run as root"
                 : "");
  }
  sd_bus_error_free(&busError);
  sd_bus_message_unref(reply);
  return code >= 0;
}

bool SystemdUnitControl::startUnit(const std::string& unit, std::string& error) {
  return call("StartUnit", unit, error);
}

bool SystemdUnitControl::stopUnit(const std::string& unit, std::string& error) {
  return call("StopUnit", unit, error);
}

std::string SystemdUnitControl::activeState(const std::string& unit, std::string& error) {
  sd_bus_error busError = SD_BUS_ERROR_NULL;
  sd_bus_message* reply = nullptr;
  int code = sd_bus_call_method(bus_, kService, kManagerPath, kManager, "GetUnit", &busError,
                                &reply, "s", unit.c_str());
  if (code < 0) {
    const bool notLoaded = sd_bus_error_has_name(&busError, "org.freedesktop.systemd1.NoSuchUnit");
    if (!notLoaded) error = "GetUnit " + unit + " failed: " + describe(busError, code);
    sd_bus_error_free(&busError);
    return notLoaded ? "inactive" : "";
  }
  const char* path = nullptr;
  code = sd_bus_message_read(reply, "o", &path);
  std::string objectPath = code >= 0 && path ? path : "";
  sd_bus_message_unref(reply);
  if (objectPath.empty()) {
    error = "GetUnit " + unit + ": unexpected reply";
    return "";
  }
  char* state = nullptr;
  code = sd_bus_get_property_string(bus_, kService, objectPath.c_str(), kUnit, "ActiveState",
                                    &busError, &state);
  if (code < 0) {
    error = "ActiveState of " + unit + ": " + describe(busError, code);
    sd_bus_error_free(&busError);
    return "";
  }
  std::string result = state;
  std::free(state);
  return result;
}

}  // namespace pipescan::hardware
