#include "text_format.h"

#include <cstdarg>
#include <cstdio>

namespace pipescan::calibration {

std::string formatText(const char* pattern, ...) {
  char text[512];
  va_list arguments;
  va_start(arguments, pattern);
  std::vsnprintf(text, sizeof text, pattern, arguments);
  va_end(arguments);
  return text;
}

}  // namespace pipescan::calibration
