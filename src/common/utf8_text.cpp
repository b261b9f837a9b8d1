#include "pipescan/common/utf8_text.h"

namespace pipescan {

std::optional<char32_t> nextCodePoint(std::string_view text, std::size_t& position) {
  const auto lead = static_cast<unsigned char>(text[position]);
  std::size_t length = 0;
  char32_t codePoint = 0;
  if (lead < 0x80) {
    ++position;
    return lead;
  }
  if ((lead & 0xE0u) == 0xC0u) {
    length = 2;
    codePoint = lead & 0x1Fu;
  } else if ((lead & 0xF0u) == 0xE0u) {
    length = 3;
    codePoint = lead & 0x0Fu;
  } else if ((lead & 0xF8u) == 0xF0u) {
    length = 4;
    codePoint = lead & 0x07u;
  }
  bool wellFormed = length != 0 && position + length <= text.size();
  for (std::size_t k = 1; wellFormed && k < length; ++k) {
    const auto next = static_cast<unsigned char>(text[position + k]);
    wellFormed = (next & 0xC0u) == 0x80u;
    codePoint = (codePoint << 6) | (next & 0x3Fu);
  }
  // Overlong forms, surrogates and values above U+10FFFF are not UTF-8 either (RFC 3629).
  static constexpr char32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};
  wellFormed = wellFormed && codePoint >= kSmallest[length] && codePoint <= 0x10FFFF &&
               !(codePoint >= 0xD800 && codePoint <= 0xDFFF);
  if (!wellFormed) {
    ++position;
    return std::nullopt;
  }
  position += length;
  return codePoint;
}

std::string wellFormedUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t start = i;
    if (nextCodePoint(text, i)) {
      out.append(text.substr(start, i - start));
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
    }
  }
  return out;
}

}  // namespace pipescan
