#include "command_line.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "pipescan/common/input_error.h"

namespace pipescan::app {

CommandLine::CommandLine(const std::string& command, const std::vector<std::string>& arguments,
                         const std::set<std::string>& valueOptions,
                         const std::set<std::string>& flagOptions)
    : command_(command) {
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const std::string& argument = arguments[i];
    if (argument.rfind("--", 0) != 0 || argument == "--") {
      positional_.push_back(argument);
      continue;
    }
    std::string name = argument.substr(2);
    std::optional<std::string> inlineValue;
    if (const auto equals = name.find('='); equals != std::string::npos) {
      inlineValue = name.substr(equals + 1);
      name = name.substr(0, equals);
    }
    if (flagOptions.count(name)) {
      if (inlineValue) throw InputError("pipescan " + command_ + ": --" + name + " takes no value");
      flags_.insert(name);
    } else if (valueOptions.count(name)) {
      if (inlineValue) {
        values_[name] = *inlineValue;
      } else if (i + 1 < arguments.size()) {
        values_[name] = arguments[++i];
      } else {
        throw InputError("pipescan " + command_ + ": --" + name + " needs a value");
      }
    } else {
      std::string known;
      for (const auto& option : valueOptions) known += " --" + option;
      for (const auto& option : flagOptions) known += " --" + option;
      throw InputError("pipescan " + command_ + ": unknown option --" + name + " (known:" + known +
                       ")");
    }
  }
}

bool CommandLine::has(const std::string& option) const {
  return flags_.count(option) > 0 || values_.count(option) > 0;
}

std::optional<std::string> CommandLine::value(const std::string& option) const {
  const auto found = values_.find(option);
  if (found == values_.end()) return std::nullopt;
  return found->second;
}

std::string CommandLine::valueOr(const std::string& option, const std::string& fallback) const {
  return value(option).value_or(fallback);
}

long long CommandLine::intValue(const std::string& option, long long fallback, long long min,
                                long long max) const {
  const auto text = value(option);
  if (!text) return fallback;
  errno = 0;
  char* end = nullptr;
  const long long parsed = std::strtoll(text->c_str(), &end, 10);
  if (errno != 0 || end == text->c_str() || *end != '\0' || parsed < min || parsed > max) {
    throw InputError("pipescan " + command_ + ": --" + option + " must be an integer in [" +
                     std::to_string(min) + ", " + std::to_string(max) + "], got '" + *text + "'");
  }
  return parsed;
}

double CommandLine::doubleValue(const std::string& option, double fallback, double min,
                                double max) const {
  const auto text = value(option);
  if (!text) return fallback;
  errno = 0;
  char* end = nullptr;
  const double parsed = std::strtod(text->c_str(), &end);
  if (errno != 0 || end == text->c_str() || *end != '\0' || !std::isfinite(parsed) ||
      parsed < min || parsed > max) {
    throw InputError("pipescan " + command_ + ": --" + option + " must be a number in [" +
                     std::to_string(min) + ", " + std::to_string(max) + "], got '" + *text + "'");
  }
  return parsed;
}

void CommandLine::requirePositional(std::size_t count, const std::string& what) const {
  if (positional_.size() != count) {
    throw InputError("pipescan " + command_ + ": expected " + what + ", got " +
                     std::to_string(positional_.size()) + " positional argument(s)");
  }
}

}  // namespace pipescan::app
