#include "pipescan/common/finite_number.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <utility>

namespace pipescan {

namespace {

// Fixed-point below 1e15 with at most 9 decimals: sign + 15 digits + point + 9 digits = 26;
// the shortest scientific form of a double: sign + 17 digits + point + "e+308" = 24.
constexpr std::size_t kBufferSize = 40;

}  // namespace

bool appendFiniteNumber(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) return false;
  char buffer[kBufferSize];
  std::to_chars_result result{};
  const bool fixed = std::abs(value) < kScientificFromMagnitude;
  if (fixed) {
    result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed,
                           std::clamp(decimals, 0, kMaxFixedDecimals));
  } else {
    result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific);
  }
  // Cannot fail with this buffer (see kBufferSize); if it ever did, the buffer's content is not
  // a number and must not be written.
  if (result.ec != std::errc()) return false;
  std::string_view text(buffer, static_cast<std::size_t>(result.ptr - buffer));
  // "-0.000" reads as a sign that is not there.
  if (fixed && text.front() == '-' && text.find_first_not_of("-0.") == std::string_view::npos) {
    text.remove_prefix(1);
  }
  out.append(text);
  return true;
}

std::optional<std::string> finiteNumberText(double value, int decimals) {
  std::string text;
  if (!appendFiniteNumber(text, value, decimals)) return std::nullopt;
  return text;
}

std::string numberForMessage(double value) {
  char buffer[kBufferSize];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (result.ec != std::errc()) return "?";
  return std::string(buffer, result.ptr);
}

NumberWarnings::NumberWarnings()
    : NumberWarnings([](const std::string& line) {
        std::fprintf(stderr, "pipescan: warning: %s\n", line.c_str());
      }) {}

NumberWarnings::NumberWarnings(Sink sink) : sink_(std::move(sink)) {}

void NumberWarnings::report(std::string_view field, double value, std::string_view writtenAs) {
  ++reports_;
  if (fields_.find(field) != fields_.end()) return;
  fields_.emplace(field);
  if (!sink_) return;
  std::string line(field);
  line += ": ";
  line += numberForMessage(value);
  line += " is not a finite number; written as ";
  line += writtenAs;
  line += " (said once per field)";
  sink_(line);
}

}  // namespace pipescan
