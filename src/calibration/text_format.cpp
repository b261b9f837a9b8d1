#include "text_format.h"

#include <cstdarg>
#include <cstdio>

#include "pipescan/common/finite_number.h"

namespace pipescan::calibration {

std::string formatText(const char* pattern, ...) {
  // Measure first, then write: a long path or a 300-digit number is written whole, never cut.
  va_list arguments;
  va_start(arguments, pattern);
  va_list copy;
  va_copy(copy, arguments);
  const int length = std::vsnprintf(nullptr, 0, pattern, copy);
  va_end(copy);
  std::string text;
  if (length > 0) {
    text.resize(static_cast<std::size_t>(length));
    std::vsnprintf(text.data(), text.size() + 1, pattern, arguments);
  }
  va_end(arguments);
  return text;
}

std::string numberText(double value, int decimals) {
  return finiteNumberText(value, decimals).value_or("n/a");
}

}  // namespace pipescan::calibration
