#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pipescan::app {

/// Minimal parser for `pipescan <command> [positional...] [--option value] [--flag]`.
/// Options are declared up front so that a mistyped option is an error naming it, not a silent
/// default. Throws InputError (naming the option and what it expects) on bad input.
/// Thread-compatible.
class CommandLine {
 public:
  /// `valueOptions` take a value (`--out DIR`), `flagOptions` do not (`--help`).
  CommandLine(const std::string& command, const std::vector<std::string>& arguments,
              const std::set<std::string>& valueOptions, const std::set<std::string>& flagOptions);

  bool has(const std::string& option) const;
  std::optional<std::string> value(const std::string& option) const;
  std::string valueOr(const std::string& option, const std::string& fallback) const;
  /// The option's value as an integer in [min, max]; `fallback` when absent.
  long long intValue(const std::string& option, long long fallback, long long min,
                     long long max) const;
  /// The option's value as a finite number in [min, max]; `fallback` when absent.
  double doubleValue(const std::string& option, double fallback, double min, double max) const;
  const std::vector<std::string>& positional() const { return positional_; }
  /// Throws unless exactly `count` positional arguments were given; `what` names them.
  void requirePositional(std::size_t count, const std::string& what) const;

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

/// `pipescan sim`: render a simulated scenario into a RUN directory.
int runSimCommand(const std::vector<std::string>& arguments);
/// `pipescan process`: measure every frame of a RUN directory into an OUT directory.
int runProcessCommand(const std::vector<std::string>& arguments);
/// `pipescan detect`: find the laser ring in one image, for tuning on real images.
int runDetectCommand(const std::vector<std::string>& arguments);
/// `pipescan calibrate`: calibrate the rig's cameras from chessboard views into rig.yaml.
int runCalibrateCommand(const std::vector<std::string>& arguments);
/// `pipescan devices`: the cameras and GPIO chips, for writing the config (devices_command.cpp).
int runDevicesCommand(const std::vector<std::string>& arguments);
/// `pipescan station`: the surface station (station_command.cpp).
int runStationCommand(const std::vector<std::string>& arguments);

}  // namespace pipescan::app
