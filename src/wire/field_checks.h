#pragma once

// Range checks the wire's decoders share (docs/wire.md "Limits", pipescan/wire/wire_limits.h),
// and the conformance helpers its encoders use so that they never send what the decoders
// refuse. Internal to src/wire. The checks allocate nothing unless there is a problem to put
// into words.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "pipescan/common/finite_number.h"
#include "pipescan/common/utf8_text.h"
#include "pipescan/wire/wire_limits.h"

namespace pipescan::wire::detail {

/// Every finite double: the "range" of fields whose only rule is to be a number.
inline constexpr ValueRange kFiniteRange{std::numeric_limits<double>::lowest(),
                                         std::numeric_limits<double>::max()};

/// A field found outside its range; empty (field == nullptr) when there is none.
struct OutOfRange {
  const char* field = nullptr;  ///< The wire's field name, e.g. "diameter_mm".
  double value = 0.0;
  ValueRange range{0.0, 0.0};
  const char* unit = "";
  bool maxExcluded = false;  ///< The range is [min, max) (clock_deg).
  explicit operator bool() const { return field != nullptr; }
};

/// `value` against `range`: empty when inside.
inline OutOfRange checkRange(const char* field, double value, ValueRange range,
                             const char* unit = "") {
  if (range.contains(value)) return {};
  return {field, value, range, unit, false};
}

/// "<prefix><field> = <value> is outside [min, max] <unit>", or "... is not a finite number"
/// for the kFiniteRange fields.
inline std::string describe(const OutOfRange& problem, std::string_view prefix = {}) {
  std::string text(prefix);
  text += problem.field;
  text += " = ";
  text += numberForMessage(problem.value);
  if (problem.range.min == kFiniteRange.min && problem.range.max == kFiniteRange.max) {
    return text + " is not a finite number";
  }
  text += " is outside [" + numberForMessage(problem.range.min) + ", " +
          numberForMessage(problem.range.max) + (problem.maxExcluded ? ")" : "]");
  if (problem.unit[0] != '\0') text += std::string(" ") + problem.unit;
  return text;
}

/// A counter or sequence against its maximum (exclusive): the problem in words, or nullopt.
inline std::optional<std::string> counterProblem(std::string_view field, std::uint64_t value,
                                                 std::uint64_t limit) {
  if (value < limit) return std::nullopt;
  return std::string(field) + " = " + std::to_string(value) + " is not below the limit of " +
         std::to_string(limit) + " (2^" + std::to_string(std::countr_zero(limit)) + ")";
}

/// A text field: at most `maxBytes` bytes, UTF-8 (protobuf checks that when parsing strings),
/// no control characters (U+0000..U+001F, U+007F..U+009F: a station prints these texts). The
/// problem in words (never quoting the text itself, which may be anything), or nullopt.
inline std::optional<std::string> textProblem(std::string_view field, std::string_view text,
                                              std::size_t maxBytes) {
  if (text.size() > maxBytes) {
    return std::string(field) + " has " + std::to_string(text.size()) +
           " bytes, more than the limit of " + std::to_string(maxBytes);
  }
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t at = i;
    const std::optional<char32_t> c = nextCodePoint(text, i);
    if (!c) return std::string(field) + " is not valid UTF-8 (at byte " + std::to_string(at) + ")";
    if (isControlCharacter(*c)) {
      return std::string(field) + " contains a control character (code " +
             std::to_string(static_cast<std::uint32_t>(*c)) + ") at byte " + std::to_string(at);
    }
  }
  return std::nullopt;
}

/// `value` if `range` holds it, else 0: what an encoder sends for a figure it cannot vouch for
/// (0 is each such field's "unknown / none yet").
inline double inRangeOrZero(double value, ValueRange range) {
  return range.contains(value) ? value : 0.0;
}

/// `text` made to pass textProblem: bytes that are not UTF-8 and control characters become
/// U+FFFD, and it is cut at a character boundary to at most `maxBytes` bytes.
inline std::string conformingText(std::string_view text, std::size_t maxBytes) {
  std::string out;
  out.reserve(std::min(text.size(), maxBytes));
  constexpr std::string_view kReplacement = "\xEF\xBF\xBD";
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t at = i;
    const std::optional<char32_t> c = nextCodePoint(text, i);
    const std::string_view piece =
        c && !isControlCharacter(*c) ? text.substr(at, i - at) : kReplacement;
    if (out.size() + piece.size() > maxBytes) break;
    out.append(piece);
  }
  return out;
}

}  // namespace pipescan::wire::detail
