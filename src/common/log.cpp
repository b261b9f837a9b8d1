#include "pipescan/common/log.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pipescan::log {

namespace detail {
// Constant-initialised: a line logged by another file's static initialiser finds it ready.
constexpr auto kDefault = static_cast<std::uint8_t>(kDefaultLevel);
static_assert(kCategoryCount == 7, "one initial threshold per category");
std::array<std::atomic<std::uint8_t>, kCategoryCount> thresholds = {
    {{kDefault}, {kDefault}, {kDefault}, {kDefault}, {kDefault}, {kDefault}, {kDefault}}};
}  // namespace detail

namespace {

constexpr std::array<std::string_view, kCategoryCount> kCategoryNames = {
    "daemon", "record", "config", "service", "tether", "pipeline", "hardware"};

constexpr std::size_t kMaxIdentifierBytes = 31;

// Set once by initialize() before any thread logs (documented), read by every line after:
// plain statics suffice, as for the stderr they describe.
char gIdentifier[kMaxIdentifierBytes + 1] = "pipescan";
std::atomic<Format> gFormat{Format::Plain};

constexpr std::string_view kCut = "...";

// Appends `text` to buffer[used..capacity), as much as fits; returns the new length.
std::size_t append(char* buffer, std::size_t used, std::size_t capacity, std::string_view text) {
  const std::size_t count = std::min(text.size(), capacity - used);
  std::memcpy(buffer + used, text.data(), count);
  return used + count;
}

// The prefix in front of every message: "<4>tether: " or "pipescand: warning: tether: ".
std::size_t writePrefix(char* buffer, std::size_t capacity, Category category, Level level) {
  std::size_t used = 0;
  if (gFormat.load(std::memory_order_relaxed) == Format::Journal) {
    const char priority[] = {'<', static_cast<char>('0' + static_cast<int>(level)), '>'};
    used = append(buffer, used, capacity, std::string_view(priority, sizeof(priority)));
  } else {
    used = append(buffer, used, capacity, gIdentifier);
    used = append(buffer, used, capacity, ": ");
    used = append(buffer, used, capacity, levelName(level));
    used = append(buffer, used, capacity, ": ");
  }
  used = append(buffer, used, capacity, categoryName(category));
  return append(buffer, used, capacity, ": ");
}

// Ends the line at `used` (cut to fit, newlines inside made spaces) and writes it with one
// write(2). A pipe or socket takes a write of at most PIPE_BUF whole; a regular file may take
// part of one only when the disk is full, and then the rest is tried once more.
void finishAndWrite(char* buffer, std::size_t begin, std::size_t used, bool cut) {
  for (std::size_t i = begin; i < used; ++i) {
    if (buffer[i] == '\n' || buffer[i] == '\r') buffer[i] = ' ';
  }
  if (cut) {
    used = std::min(used, kMaxLineBytes - 1 - kCut.size());
    used = append(buffer, used, kMaxLineBytes, kCut);
  }
  buffer[used++] = '\n';
  const int savedErrno = errno;
  std::size_t written = 0;
  for (int attempt = 0; attempt < 2 && written < used;) {
    const ssize_t result = ::write(STDERR_FILENO, buffer + written, used - written);
    if (result < 0) {
      if (errno == EINTR) continue;
      break;
    }
    written += static_cast<std::size_t>(result);
    ++attempt;
  }
  errno = savedErrno;
}

}  // namespace

std::string_view levelName(Level level) noexcept {
  switch (level) {
    case Level::Error:
      return "error";
    case Level::Warning:
      return "warning";
    case Level::Notice:
      return "notice";
    case Level::Info:
      return "info";
    case Level::Debug:
      return "debug";
  }
  return "?";
}

std::optional<Level> levelFromName(std::string_view name) noexcept {
  for (const Level level : kLevels) {
    if (levelName(level) == name) return level;
  }
  return std::nullopt;
}

std::string_view categoryName(Category category) noexcept {
  const auto index = static_cast<std::size_t>(category);
  return index < kCategoryNames.size() ? kCategoryNames[index] : "?";
}

std::optional<Category> categoryFromName(std::string_view name) noexcept {
  for (const Category category : kCategories) {
    if (categoryName(category) == name) return category;
  }
  return std::nullopt;
}

void setLevel(Category category, Level level) noexcept {
  detail::thresholds[static_cast<std::size_t>(category)].store(static_cast<std::uint8_t>(level),
                                                               std::memory_order_relaxed);
}

void setLevel(Level level) noexcept {
  for (const Category category : kCategories) setLevel(category, level);
}

Level level(Category category) noexcept {
  return static_cast<Level>(
      detail::thresholds[static_cast<std::size_t>(category)].load(std::memory_order_relaxed));
}

Format detectFormat(int fd, const char* journalStream) noexcept {
  if (journalStream == nullptr) return Format::Plain;
  // "DEVICE:INODE", both decimal (systemd.exec(5)).
  const std::string_view text(journalStream);
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) return Format::Plain;
  std::uint64_t device = 0;
  std::uint64_t inode = 0;
  const char* const deviceEnd = text.data() + colon;
  const char* const inodeEnd = text.data() + text.size();
  const auto deviceRead = std::from_chars(text.data(), deviceEnd, device);
  const auto inodeRead = std::from_chars(deviceEnd + 1, inodeEnd, inode);
  if (colon == 0 || deviceRead.ec != std::errc() || deviceRead.ptr != deviceEnd ||
      colon + 1 == text.size() || inodeRead.ec != std::errc() || inodeRead.ptr != inodeEnd) {
    return Format::Plain;
  }
  struct stat status {};
  if (::fstat(fd, &status) != 0) return Format::Plain;
  return static_cast<std::uint64_t>(status.st_dev) == device &&
                 static_cast<std::uint64_t>(status.st_ino) == inode
             ? Format::Journal
             : Format::Plain;
}

void initialize(std::string_view identifier) {
  const std::size_t count = std::min(identifier.size(), kMaxIdentifierBytes);
  std::memcpy(gIdentifier, identifier.data(), count);
  gIdentifier[count] = '\0';
  setFormat(detectFormat(STDERR_FILENO, std::getenv("JOURNAL_STREAM")));
}

void setFormat(Format format) noexcept {
  gFormat.store(format, std::memory_order_relaxed);
}

Format format() noexcept {
  return gFormat.load(std::memory_order_relaxed);
}

void write(Category category, Level level, std::string_view message) noexcept {
  if (!enabled(category, level)) return;
  char buffer[kMaxLineBytes];
  // One byte is kept for the newline.
  const std::size_t capacity = kMaxLineBytes - 1;
  const std::size_t begin = writePrefix(buffer, capacity, category, level);
  const std::size_t used = append(buffer, begin, capacity, message);
  finishAndWrite(buffer, begin, used, begin + message.size() > capacity);
}

void print(Category category, Level level, const char* format, ...) noexcept {
  if (!enabled(category, level)) return;
  const int savedErrno = errno;  // the caller's, for a "%m" in the format
  char buffer[kMaxLineBytes];
  const std::size_t capacity = kMaxLineBytes - 1;
  const std::size_t begin = writePrefix(buffer, capacity, category, level);
  std::va_list arguments;
  va_start(arguments, format);
  // vsnprintf writes a terminating NUL, which the newline then replaces.
  const int length = std::vsnprintf(buffer + begin, capacity + 1 - begin, format, arguments);
  va_end(arguments);
  const std::size_t wanted = length < 0 ? 0 : static_cast<std::size_t>(length);
  const std::size_t used = std::min(begin + wanted, capacity);
  finishAndWrite(buffer, begin, used, begin + wanted > capacity);
  errno = savedErrno;
}

}  // namespace pipescan::log
