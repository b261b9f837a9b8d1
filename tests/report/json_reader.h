#pragma once

// A small, strict JSON reader (RFC 8259) for checking summary.json in tests: independent of the
// writer, it rejects trailing commas, bare words, unescaped control characters and garbage
// after the value.

#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace pipescan::testing {

struct JsonValue;
using JsonObject = std::map<std::string, JsonValue>;
using JsonArray = std::vector<JsonValue>;

struct JsonValue {
  std::variant<std::nullptr_t, bool, double, std::string, std::shared_ptr<JsonArray>,
               std::shared_ptr<JsonObject>>
      value;
  bool isNull() const { return std::holds_alternative<std::nullptr_t>(value); }
  bool isNumber() const { return std::holds_alternative<double>(value); }
  double number() const { return std::get<double>(value); }
  bool boolean() const { return std::get<bool>(value); }
  const std::string& string() const { return std::get<std::string>(value); }
  const JsonObject& object() const { return *std::get<std::shared_ptr<JsonObject>>(value); }
  bool isObject() const { return std::holds_alternative<std::shared_ptr<JsonObject>>(value); }
};

class JsonReader {
 public:
  static JsonValue parse(const std::string& text) {
    JsonReader reader(text);
    JsonValue value = reader.parseValue();
    reader.skipSpace();
    if (reader.position_ != text.size()) reader.fail("text after the value");
    return value;
  }

 private:
  explicit JsonReader(const std::string& text) : text_(text) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(position_));
  }
  void skipSpace() {
    while (position_ < text_.size() && (text_[position_] == ' ' || text_[position_] == '\n' ||
                                        text_[position_] == '\r' || text_[position_] == '\t')) {
      ++position_;
    }
  }
  char peek() const { return position_ < text_.size() ? text_[position_] : '\0'; }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++position_;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (text_.compare(position_, w.size(), w) != 0) return false;
    position_ += w.size();
    return true;
  }

  JsonValue parseValue() {
    skipSpace();
    const char c = peek();
    if (c == '{') return parseObject();
    if (c == '[') return parseArray();
    if (c == '"') return JsonValue{parseString()};
    if (literal("null")) return JsonValue{nullptr};
    if (literal("true")) return JsonValue{true};
    if (literal("false")) return JsonValue{false};
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) return JsonValue{parseNumber()};
    fail("unexpected character");
  }

  JsonValue parseObject() {
    expect('{');
    auto object = std::make_shared<JsonObject>();
    skipSpace();
    if (peek() == '}') {
      ++position_;
      return JsonValue{object};
    }
    while (true) {
      skipSpace();
      const std::string key = parseString();
      if (object->count(key) != 0) fail("duplicate key " + key);
      skipSpace();
      expect(':');
      (*object)[key] = parseValue();
      skipSpace();
      if (peek() == ',') {
        ++position_;
        continue;
      }
      expect('}');
      return JsonValue{object};
    }
  }

  JsonValue parseArray() {
    expect('[');
    auto array = std::make_shared<JsonArray>();
    skipSpace();
    if (peek() == ']') {
      ++position_;
      return JsonValue{array};
    }
    while (true) {
      array->push_back(parseValue());
      skipSpace();
      if (peek() == ',') {
        ++position_;
        continue;
      }
      expect(']');
      return JsonValue{array};
    }
  }

  std::string parseString() {
    expect('"');
    std::string out;
    while (true) {
      if (position_ >= text_.size()) fail("unterminated string");
      const char c = text_[position_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      const char e = text_[position_++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          const long code = std::strtol(text_.substr(position_, 4).c_str(), nullptr, 16);
          position_ += 4;
          if (code >= 0x80) fail("non-ASCII \\u escape (not used by the writer)");
          out += static_cast<char>(code);
          break;
        }
        default:
          fail("bad escape");
      }
    }
  }

  double parseNumber() {
    const std::size_t start = position_;
    if (peek() == '-') ++position_;
    if (peek() == '0') {
      ++position_;
    } else {
      if (!std::isdigit(static_cast<unsigned char>(peek()))) fail("digit expected");
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++position_;
    }
    if (peek() == '.') {
      ++position_;
      if (!std::isdigit(static_cast<unsigned char>(peek()))) fail("digit expected after '.'");
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++position_;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++position_;
      if (peek() == '+' || peek() == '-') ++position_;
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++position_;
    }
    return std::strtod(text_.substr(start, position_ - start).c_str(), nullptr);
  }

  const std::string& text_;
  std::size_t position_ = 0;
};

}  // namespace pipescan::testing
