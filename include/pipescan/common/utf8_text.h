#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace pipescan {

/// The code point whose UTF-8 encoding starts at text[position], with `position` moved past it;
/// std::nullopt, with `position` moved one byte on, when the bytes there are not well-formed
/// UTF-8 (a stray continuation byte, a truncated sequence, an overlong form, a surrogate, a
/// value above U+10FFFF). Precondition: position < text.size(). Thread-safe.
std::optional<char32_t> nextCodePoint(std::string_view text, std::size_t& position);

/// True for the C0 controls (U+0000..U+001F), DEL (U+007F) and the C1 controls
/// (U+0080..U+009F): characters that move a terminal's cursor, clear it or start an escape
/// sequence, and that no label or status text needs.
constexpr bool isControlCharacter(char32_t c) {
  return c < 0x20 || (c >= 0x7F && c <= 0x9F);
}

/// `text` with every byte that is not part of well-formed UTF-8 replaced by U+FFFD, so that
/// what is written from it (JSON, HTML) is UTF-8 whatever the input (a file name in another
/// encoding). Well-formed text comes back unchanged. Thread-safe.
std::string wellFormedUtf8(std::string_view text);

}  // namespace pipescan
