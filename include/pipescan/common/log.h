#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

/// The one logger of the daemon's modules (libcamera's model): every line has a level and a
/// category (the module it is about), each category has its own level, set at run time (the
/// config's [log] table, `pipescand --log-level`, `--log CATEGORY=LEVEL`). A line goes to stderr
/// with one write(2), so lines of different threads never interleave; to the journal it carries
/// the syslog priority prefix "<N>" that journald's SyslogLevelPrefix= reads.
///
/// The logger is process-wide state, like the stderr it writes to: the one global of the core
/// library. It lives in common so that every runtime module (record is the first) can use it.
///
/// Cost: PIPESCAN_LOG tests one relaxed atomic load; a line below its category's level formats
/// nothing and evaluates none of its arguments. A line that is written is formatted into a
/// buffer on the stack (vsnprintf): no heap allocation either way. A stage thread may log, but
/// rarely (a state change, a failure), never per frame: the write is a system call.
///
/// Usage:
///   PIPESCAN_LOG(Tether, Warning, "publishing on %s failed: %s", endpoint.c_str(), why);
///   if (log::enabled(log::Category::Pipeline, log::Level::Debug)) { ...costly summary... }
namespace pipescan::log {

/// Severities, valued as syslog priorities (the "<N>" journald reads). Lower is more severe.
enum class Level : std::uint8_t { Error = 3, Warning = 4, Notice = 5, Info = 6, Debug = 7 };

/// The modules that log, in the order of the runtime's module chain. A fixed table rather than
/// self-registering objects: the config validates category names before anything runs, and a
/// registering object in a static library is dropped when nothing references its file.
enum class Category : std::uint8_t { Daemon, Record, Config, Service, Tether, Pipeline, Hardware };

inline constexpr std::size_t kCategoryCount = 7;
inline constexpr std::array<Category, kCategoryCount> kCategories = {
    Category::Daemon, Category::Record,   Category::Config,  Category::Service,
    Category::Tether, Category::Pipeline, Category::Hardware};
inline constexpr std::array<Level, 5> kLevels = {Level::Error, Level::Warning, Level::Notice,
                                                 Level::Info, Level::Debug};

/// The level every category starts at (and the config's default for log.level).
inline constexpr Level kDefaultLevel = Level::Info;

/// "error", "warning", "notice", "info", "debug": the names the config and the flags use.
std::string_view levelName(Level level) noexcept;
/// The level named `name` (exactly as levelName writes it), or nothing.
std::optional<Level> levelFromName(std::string_view name) noexcept;
/// "daemon", "record", "config", "service", "tether", "pipeline", "hardware".
std::string_view categoryName(Category category) noexcept;
/// The category named `name` (exactly as categoryName writes it), or nothing.
std::optional<Category> categoryFromName(std::string_view name) noexcept;

namespace detail {
/// Per category, the least severe level written. Relaxed: a level change needs no ordering
/// with other memory; a thread sees it at its next line.
extern std::array<std::atomic<std::uint8_t>, kCategoryCount> thresholds;
}  // namespace detail

/// Whether a line of `level` in `category` would be written. Thread-safe, lock-free, no
/// system call.
inline bool enabled(Category category, Level level) noexcept {
  return static_cast<std::uint8_t>(level) <=
         detail::thresholds[static_cast<std::size_t>(category)].load(std::memory_order_relaxed);
}

/// Sets the level of one category (lines of `level` and more severe are written). Thread-safe.
void setLevel(Category category, Level level) noexcept;
/// Sets the level of every category. Thread-safe.
void setLevel(Level level) noexcept;
/// The current level of `category`. Thread-safe.
Level level(Category category) noexcept;

/// How lines are written. Plain: "IDENT: LEVEL: CATEGORY: message" for a terminal, a file or
/// the tests. Journal: "<N>CATEGORY: message", N the syslog priority; journald strips "<N>",
/// files the line at that priority and adds the identifier and PID itself.
enum class Format : std::uint8_t { Plain, Journal };

/// Journal when `fd` is the stream the service manager connected to the journal: the
/// environment's JOURNAL_STREAM ("DEVICE:INODE", `journalStream`, may be null) names the same
/// device and inode as fstat(fd) (sd-daemon(3)). Plain otherwise: not set, malformed, or fd was
/// redirected elsewhere (a child whose stderr goes to a file inherits the variable).
Format detectFormat(int fd, const char* journalStream) noexcept;

/// Sets the identifier of plain lines ("pipescand"; at most 31 bytes, the rest is cut) and the
/// format: detectFormat(2, getenv("JOURNAL_STREAM")). Call once at start, before threads log.
void initialize(std::string_view identifier);
/// Sets the format explicitly (tests). Call before threads log.
void setFormat(Format format) noexcept;
Format format() noexcept;

/// The longest line written, prefix and newline included; a longer message is cut and ends in
/// "...". Within PIPE_BUF (4096), so a write(2) to a pipe or socket is never split.
inline constexpr std::size_t kMaxLineBytes = 2048;

/// Writes `message` as one line of `level` in `category` to stderr, unless the level is off
/// there. A newline inside the message becomes a space (one message, one journal entry).
/// Thread-safe (one write(2) per line), no heap allocation, errno preserved; a failing write
/// is ignored (there is nowhere left to report it).
void write(Category category, Level level, std::string_view message) noexcept;

/// As write(), the message formatted by vsnprintf from `format` and the arguments.
[[gnu::format(printf, 3, 4)]] void print(Category category, Level level, const char* format,
                                         ...) noexcept;

}  // namespace pipescan::log

/// Logs a printf-style line: PIPESCAN_LOG(Tether, Warning, "lost %d rings", n). CATEGORY and
/// LEVEL are the enumerators' names. The arguments are evaluated only when the line is written.
#define PIPESCAN_LOG(CATEGORY, LEVEL, ...)                                                       \
  do {                                                                                           \
    if (::pipescan::log::enabled(::pipescan::log::Category::CATEGORY,                            \
                                 ::pipescan::log::Level::LEVEL)) {                               \
      ::pipescan::log::print(::pipescan::log::Category::CATEGORY, ::pipescan::log::Level::LEVEL, \
                             __VA_ARGS__);                                                       \
    }                                                                                            \
  } while (false)
