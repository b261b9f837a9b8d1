#include "config/toml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

#include "pipescan/common/input_error.h"

namespace pipescan::config {

namespace {

constexpr std::string_view kOverridePrefix = "--set ";

bool isOverrideSource(const toml::source_region& source) {
  return source.path && source.path->starts_with(kOverridePrefix);
}

// Shortest text that reads back to `value` (1e+06, 0.1, 30).
std::string formatNumber(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

std::string inQuotes(std::string_view text) {
  return "\"" + std::string(text) + "\"";
}

// The value of a node as a message quotes it: strings quoted, numbers as written.
std::string describeValue(const toml::node& node) {
  if (const auto* text = node.as_string()) return inQuotes(text->get());
  if (const auto* integer = node.as_integer()) return std::to_string(integer->get());
  if (const auto* number = node.as_floating_point()) return formatNumber(number->get());
  if (const auto* flag = node.as_boolean()) return flag->get() ? "true" : "false";
  return describeType(node.type());
}

}  // namespace

std::string describeSource(const toml::source_region& source, const std::string& fileName) {
  if (isOverrideSource(source)) return *source.path;
  std::string where = source.path && !source.path->empty() ? *source.path : fileName;
  if (source.begin) {
    where += ":" + std::to_string(source.begin.line) + ":" + std::to_string(source.begin.column);
  }
  return where;
}

std::string describeType(toml::node_type type) {
  switch (type) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string overrideSourceName(std::string_view text) {
  return std::string(kOverridePrefix) + std::string(text);
}

std::string ReadContext::where(std::string_view fullKey) const {
  const auto found = locations.find(fullKey);
  return found == locations.end() ? fileName : found->second;
}

TableReader::TableReader(const toml::table* table, std::string path, ReadContext& context)
    : table_(table), path_(std::move(path)), context_(context) {}

std::string TableReader::fullKey(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* TableReader::find(std::string_view key) {
  known_.emplace_back(key);
  if (context_.keysAsked) context_.keysAsked->push_back(fullKey(key));
  const toml::node* node = table_ ? table_->get(key) : nullptr;
  if (node) context_.locations[fullKey(key)] = describeSource(node->source(), context_.fileName);
  return node;
}

void TableReader::fail(const toml::node& node, std::string_view key,
                       const std::string& what) const {
  throw InputError(describeSource(node.source(), context_.fileName) + ": " + fullKey(key) + " " +
                   what);
}

void TableReader::readBool(std::string_view key, bool& out) {
  const toml::node* node = find(key);
  if (!node) return;
  if (!node->is_boolean()) fail(*node, key, "must be true or false, got " + describeValue(*node));
  out = node->as_boolean()->get();
}

void TableReader::readString(std::string_view key, std::string& out) {
  stringNode(key, out);
}

void TableReader::readPath(std::string_view key, std::string& out) {
  const toml::node* node = stringNode(key, out);
  if (!node || out.empty()) return;
  const std::filesystem::path path(out);
  const std::filesystem::path& base =
      isOverrideSource(node->source()) ? context_.overrideDirectory : context_.baseDirectory;
  if (path.is_relative() && !base.empty()) out = (base / path).lexically_normal().string();
}

const toml::node* TableReader::stringNode(std::string_view key, std::string& out) {
  const toml::node* node = find(key);
  if (!node) return nullptr;
  if (!node->is_string()) {
    fail(*node, key, "must be a string (in quotes), got " + describeType(node->type()));
  }
  out = node->as_string()->get();
  return node;
}

std::optional<std::int64_t> TableReader::integerIn(std::string_view key, std::int64_t min,
                                                   std::int64_t max) {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  if (!node->is_integer()) {
    fail(*node, key, "must be an integer, got " + describeType(node->type()));
  }
  const std::int64_t value = node->as_integer()->get();
  if (value < min || value > max) {
    fail(*node, key,
         "must be " + std::to_string(min) + ".." + std::to_string(max) + ", got " +
             std::to_string(value));
  }
  return value;
}

void TableReader::readInteger(std::string_view key, int& out, std::int64_t min, std::int64_t max) {
  if (const auto value = integerIn(key, min, max)) out = static_cast<int>(*value);
}

void TableReader::readInteger(std::string_view key, unsigned& out, std::int64_t min,
                              std::int64_t max) {
  if (const auto value = integerIn(key, min, max)) out = static_cast<unsigned>(*value);
}

void TableReader::readInteger(std::string_view key, std::int64_t& out, std::int64_t min,
                              std::int64_t max) {
  if (const auto value = integerIn(key, min, max)) out = *value;
}

void TableReader::readInteger(std::string_view key, std::uint64_t& out, std::int64_t min,
                              std::int64_t max) {
  if (const auto value = integerIn(key, min, max)) out = static_cast<std::uint64_t>(*value);
}

void TableReader::readNumber(std::string_view key, double& out, double min, double max) {
  const toml::node* node = find(key);
  if (!node) return;
  if (!node->is_number()) fail(*node, key, "must be a number, got " + describeType(node->type()));
  const double value = node->is_integer() ? static_cast<double>(node->as_integer()->get())
                                          : node->as_floating_point()->get();
  // Written so that NaN fails too.
  if (!(value >= min && value <= max)) {
    fail(
        *node, key,
        "must be " + formatNumber(min) + ".." + formatNumber(max) + ", got " + formatNumber(value));
  }
  out = value;
}

std::size_t TableReader::readChoice(std::string_view key, const std::vector<std::string>& names,
                                    std::size_t current) {
  const toml::node* node = find(key);
  if (!node) return current;
  const auto* text = node->as_string();
  const auto found = text ? std::find(names.begin(), names.end(), text->get()) : names.end();
  if (found == names.end()) {
    std::string list;
    for (const auto& name : names) list += (list.empty() ? "" : ", ") + inQuotes(name);
    fail(*node, key, "must be one of " + list + ", got " + describeValue(*node));
  }
  return static_cast<std::size_t>(found - names.begin());
}

void TableReader::readChoice(std::string_view key, const std::vector<std::string>& names,
                             std::string& out) {
  const std::size_t kept = names.size();
  const std::size_t index = readChoice(key, names, kept);
  if (index != kept) out = names[index];
}

void TableReader::readIntegerTable(std::string_view key,
                                   std::vector<std::pair<std::string, std::int64_t>>& out) {
  const toml::node* node = find(key);
  if (!node) return;
  const toml::table* entries = node->as_table();
  if (!entries) {
    fail(*node, key,
         "must be a table of name = integer ({ \"Brightness\" = 0 }), got " +
             describeType(node->type()));
  }
  struct Entry {
    bool fromOverride;
    toml::source_position position;
    std::string name;
    std::int64_t value;
  };
  std::vector<Entry> listed;
  for (const auto& [name, value] : *entries) {
    if (!value.is_integer()) {
      throw InputError(describeSource(value.source(), context_.fileName) + ": " + fullKey(key) +
                       "." + std::string(name.str()) + " must be an integer, got " +
                       describeType(value.type()));
    }
    listed.push_back({isOverrideSource(value.source()), value.source().begin,
                      std::string(name.str()), value.as_integer()->get()});
  }
  // toml++ keeps keys sorted by name; controls apply in the order the user wrote them.
  std::stable_sort(listed.begin(), listed.end(), [](const Entry& a, const Entry& b) {
    if (a.fromOverride != b.fromOverride) return b.fromOverride;
    if (a.fromOverride) return false;
    return a.position < b.position;
  });
  out.clear();
  for (auto& entry : listed) out.emplace_back(std::move(entry.name), entry.value);
}

TableReader TableReader::table(std::string_view key) {
  const toml::node* node = find(key);
  if (node && !node->is_table()) {
    fail(*node, key, "must be a table ([" + fullKey(key) + "]), got " + describeType(node->type()));
  }
  return TableReader(node ? node->as_table() : nullptr, fullKey(key), context_);
}

void TableReader::finish() const {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    if (std::find(known_.begin(), known_.end(), key.str()) != known_.end()) continue;
    const auto closest = std::min_element(
        known_.begin(), known_.end(), [&key = key](const std::string& a, const std::string& b) {
          return editDistance(a, key.str()) < editDistance(b, key.str());
        });
    std::string message = std::string(node.is_table() ? "unknown table '" : "unknown key '") +
                          fullKey(key.str()) + "'";
    if (closest != known_.end()) message += " (did you mean '" + *closest + "'?)";
    const toml::source_region& source = key.source().begin ? key.source() : node.source();
    throw InputError(describeSource(source, context_.fileName) + ": " + message);
  }
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace pipescan::config
