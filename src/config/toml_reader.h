#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace pipescan::config {

/// Where a value came from, for messages: "FILE:LINE:COLUMN", "--set KEY=VALUE" for a value
/// given by an override, or `fileName` alone when toml++ has no position.
std::string describeSource(const toml::source_region& source, const std::string& fileName);

/// "a string", "an integer", ...: a TOML type as a message says it.
std::string describeType(toml::node_type type);

/// The source path toml++ records for override `text` ("--set " + text); describeSource and
/// TableReader::readPath recognise it.
std::string overrideSourceName(std::string_view text);

/// State shared by the readers of one document: how to name and resolve things, and what
/// has been read so far. Bound to one parse (thread-compatible).
struct ReadContext {
  std::string fileName;                     ///< Names the file in messages.
  std::filesystem::path baseDirectory;      ///< Resolves the file's relative paths ("" = keep).
  std::filesystem::path overrideDirectory;  ///< Resolves relative paths given by --set.
  /// Full key -> where its value was given (describeSource), for cross-field messages.
  std::map<std::string, std::string, std::less<>> locations;
  /// When set, every full key a reader is asked for is appended (daemonConfigKeys()).
  std::vector<std::string>* keysAsked = nullptr;

  /// Where `fullKey` was given, or the file name when it was not (it kept its default).
  std::string where(std::string_view fullKey) const;
};

/// Reads one TOML table (`[pipeline]`, `[cameras.left]`, the document itself) into typed
/// members: each read names a key, checks its type and range and leaves the member unchanged
/// (its default) when the key is absent. finish() then rejects every key nobody asked for.
/// All errors are InputError "WHERE: KEY must be ..., got ..." with the full dotted key.
/// Bound to one parse (thread-compatible); the table must outlive the reader.
class TableReader {
 public:
  /// `table` null: the table is absent (all reads keep defaults). `path`: its dotted name, ""
  /// for the document.
  TableReader(const toml::table* table, std::string path, ReadContext& context);

  void readBool(std::string_view key, bool& out);
  void readString(std::string_view key, std::string& out);
  /// A string naming a file or directory; relative ones resolved (see ReadContext).
  void readPath(std::string_view key, std::string& out);
  /// An integer in min..max (both inclusive).
  void readInteger(std::string_view key, int& out, std::int64_t min, std::int64_t max);
  void readInteger(std::string_view key, unsigned& out, std::int64_t min, std::int64_t max);
  void readInteger(std::string_view key, std::int64_t& out, std::int64_t min, std::int64_t max);
  void readInteger(std::string_view key, std::uint64_t& out, std::int64_t min, std::int64_t max);
  /// A float or an integer (fps = 30) in min..max.
  void readNumber(std::string_view key, double& out, double min, double max);
  /// A string that must be one of `names`; returns its index, or `current` when absent.
  std::size_t readChoice(std::string_view key, const std::vector<std::string>& names,
                         std::size_t current);
  /// A string that must be one of `names`, into `out` (kept when absent).
  void readChoice(std::string_view key, const std::vector<std::string>& names, std::string& out);
  /// A string naming one of `choices` (TOML name, value) into `out`.
  template <class Enum>
  void readEnum(std::string_view key, Enum& out,
                std::initializer_list<std::pair<std::string_view, Enum>> choices) {
    std::vector<std::string> names;
    std::size_t current = 0;
    for (const auto& [name, value] : choices) {
      if (value == out) current = names.size();
      names.emplace_back(name);
    }
    out = std::data(choices)[readChoice(key, names, current)].second;
  }
  /// A table of name = integer (V4L2 controls), in the order the file lists them; names given
  /// by overrides follow in name order.
  void readIntegerTable(std::string_view key,
                        std::vector<std::pair<std::string, std::int64_t>>& out);
  /// The sub-table `key` ([pipeline] in the document, [cameras.left] in [cameras]).
  TableReader table(std::string_view key);

  /// Throws for the first key of the table that no read asked for, naming the closest known
  /// key by edit distance.
  void finish() const;

  /// "pipeline.queue_depth" for key "queue_depth" of [pipeline].
  std::string fullKey(std::string_view key) const;

 private:
  /// The node of `key` or null; records the key as known (and where it was given).
  const toml::node* find(std::string_view key);
  [[noreturn]] void fail(const toml::node& node, std::string_view key,
                         const std::string& what) const;
  /// The string at `key` into `out`; its node, or null when absent.
  const toml::node* stringNode(std::string_view key, std::string& out);
  /// The integer at `key` checked against min..max, or nothing when absent.
  std::optional<std::int64_t> integerIn(std::string_view key, std::int64_t min, std::int64_t max);

  const toml::table* table_;
  std::string path_;
  ReadContext& context_;
  std::vector<std::string> known_;
};

/// Levenshtein distance between two keys (the "did you mean" hint).
std::size_t editDistance(std::string_view a, std::string_view b);

}  // namespace pipescan::config
