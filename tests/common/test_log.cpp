#include "pipescan/common/log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/scoped_environment.h"
#include "support/temp_dir.h"

namespace pipescan::log {
namespace {

using pipescan::testing::ScopedEnvironment;
using pipescan::testing::TempDir;

std::string fileText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

// For one test: stderr (fd 2) goes to a file, the logger writes plain lines as "pipescand" at
// the default level; everything is put back at the end.
class CapturedStderr {
 public:
  CapturedStderr() : path_(dir_ / "stderr.log") {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    REQUIRE(fd >= 0);
    saved_ = ::dup(STDERR_FILENO);
    REQUIRE(saved_ >= 0);
    REQUIRE(::dup2(fd, STDERR_FILENO) == STDERR_FILENO);
    ::close(fd);
    const ScopedEnvironment noJournal("JOURNAL_STREAM", std::nullopt);
    initialize("pipescand");
    setLevel(kDefaultLevel);
  }
  ~CapturedStderr() {
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    setFormat(Format::Plain);
    setLevel(kDefaultLevel);
  }
  CapturedStderr(const CapturedStderr&) = delete;
  CapturedStderr& operator=(const CapturedStderr&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string text() const { return fileText(path_); }

  // "DEVICE:INODE" of the file stderr now writes to, as systemd writes JOURNAL_STREAM.
  static std::string journalStreamOfStderr() {
    struct stat status {};
    REQUIRE(::fstat(STDERR_FILENO, &status) == 0);
    return std::to_string(status.st_dev) + ":" + std::to_string(status.st_ino);
  }

 private:
  TempDir dir_{"pipescan-log"};
  std::filesystem::path path_;
  int saved_ = -1;
};

TEST_CASE("plain lines name the program, the level and the category", "[log]") {
  const CapturedStderr captured;
  PIPESCAN_LOG(Tether, Warning, "station %s lost %d rings", "A", 3);
  PIPESCAN_LOG(Daemon, Info, "ready");
  write(Category::Record, Level::Error, "recorder: stopped: disk full");
  CHECK(captured.text() ==
        "pipescand: warning: tether: station A lost 3 rings\n"
        "pipescand: info: daemon: ready\n"
        "pipescand: error: record: recorder: stopped: disk full\n");
}

TEST_CASE("each category writes its level and the more severe ones only", "[log]") {
  const CapturedStderr captured;
  setLevel(Level::Notice);
  setLevel(Category::Tether, Level::Debug);
  CHECK(level(Category::Tether) == Level::Debug);
  CHECK(level(Category::Record) == Level::Notice);
  CHECK(enabled(Category::Tether, Level::Debug));
  CHECK_FALSE(enabled(Category::Record, Level::Info));
  CHECK(enabled(Category::Record, Level::Notice));
  CHECK(enabled(Category::Record, Level::Error));

  PIPESCAN_LOG(Tether, Debug, "tether debug");
  PIPESCAN_LOG(Record, Debug, "record debug");
  PIPESCAN_LOG(Record, Info, "record info");
  PIPESCAN_LOG(Record, Notice, "record notice");
  PIPESCAN_LOG(Hardware, Warning, "hardware warning");
  write(Category::Daemon, Level::Info, "daemon info");  // the function filters as the macro does
  setLevel(Category::Tether, Level::Error);
  PIPESCAN_LOG(Tether, Warning, "tether warning");
  PIPESCAN_LOG(Tether, Error, "tether error");
  CHECK(captured.text() ==
        "pipescand: debug: tether: tether debug\n"
        "pipescand: notice: record: record notice\n"
        "pipescand: warning: hardware: hardware warning\n"
        "pipescand: error: tether: tether error\n");
}

TEST_CASE("a line below its level evaluates and formats nothing", "[log]") {
  const CapturedStderr captured;
  setLevel(Category::Pipeline, Level::Warning);
  int formatted = 0;
  const auto expensive = [&formatted] {
    ++formatted;
    return "summary";
  };
  for (int frame = 0; frame < 1000; ++frame) {
    PIPESCAN_LOG(Pipeline, Debug, "frame %d: %s", frame, expensive());
  }
  CHECK(formatted == 0);
  PIPESCAN_LOG(Pipeline, Warning, "once: %s", expensive());
  CHECK(formatted == 1);
  CHECK(captured.text() == "pipescand: warning: pipeline: once: summary\n");
}

TEST_CASE("the journal prefix is used only when JOURNAL_STREAM names stderr itself", "[log]") {
  const CapturedStderr captured;
  const std::string stream = CapturedStderr::journalStreamOfStderr();
  CHECK(detectFormat(STDERR_FILENO, stream.c_str()) == Format::Journal);
  CHECK(detectFormat(STDERR_FILENO, nullptr) == Format::Plain);
  CHECK(detectFormat(STDERR_FILENO, "") == Format::Plain);
  CHECK(detectFormat(STDERR_FILENO, "12345") == Format::Plain);
  CHECK(detectFormat(STDERR_FILENO, (stream + "x").c_str()) == Format::Plain);
  CHECK(detectFormat(STDERR_FILENO, (":" + stream).c_str()) == Format::Plain);
  // Another file's device and inode: stderr was redirected after systemd set the variable.
  TempDir other("pipescan-log-other");
  std::ofstream(other / "f") << "x";
  struct stat status {};
  REQUIRE(::stat((other / "f").c_str(), &status) == 0);
  const std::string otherStream =
      std::to_string(status.st_dev) + ":" + std::to_string(status.st_ino);
  CHECK(detectFormat(STDERR_FILENO, otherStream.c_str()) == Format::Plain);

  {
    const ScopedEnvironment journal("JOURNAL_STREAM", stream);
    initialize("pipescand");
  }
  CHECK(format() == Format::Journal);
  PIPESCAN_LOG(Tether, Warning, "lost %d rings", 3);
  PIPESCAN_LOG(Record, Notice, "recorder: stopped: disk full");
  PIPESCAN_LOG(Daemon, Error, "cannot open the camera");
  {
    const ScopedEnvironment journal("JOURNAL_STREAM", otherStream);
    initialize("pipescand");
  }
  CHECK(format() == Format::Plain);
  PIPESCAN_LOG(Tether, Warning, "plain again");
  CHECK(captured.text() ==
        "<4>tether: lost 3 rings\n"
        "<5>record: recorder: stopped: disk full\n"
        "<3>daemon: cannot open the camera\n"
        "pipescand: warning: tether: plain again\n");
}

TEST_CASE("lines from many threads never interleave", "[log]") {
  const CapturedStderr captured;
  constexpr int kThreads = 8;
  constexpr int kLines = 500;
  // Lengths from a few bytes to most of a line, so that a line written in pieces would be
  // caught between another thread's pieces.
  const auto payload = [](int thread, int line) {
    return std::string(static_cast<std::size_t>((thread * 131 + line * 37) % 1500),
                       static_cast<char>('a' + thread));
  };
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([t, &payload] {
        for (int i = 0; i < kLines; ++i) {
          const std::string text = payload(t, i);
          PIPESCAN_LOG(Pipeline, Info, "thread %d line %d <%s>", t, i, text.c_str());
        }
      });
    }
  }
  const std::vector<std::string> lines = linesOf(captured.text());
  CHECK(lines.size() == static_cast<std::size_t>(kThreads * kLines));
  std::map<int, int> nextLine;  // per thread: lines of a thread come in its order
  int whole = 0;
  for (const std::string& line : lines) {
    int t = -1;
    int i = -1;
    int prefixLength = 0;
    if (std::sscanf(line.c_str(), "pipescand: info: pipeline: thread %d line %d <%n", &t, &i,
                    &prefixLength) != 2 ||
        prefixLength == 0) {
      continue;
    }
    if (line.substr(static_cast<std::size_t>(prefixLength)) != payload(t, i) + ">") continue;
    if (nextLine[t] != i) continue;
    ++nextLine[t];
    ++whole;
  }
  CHECK(whole == kThreads * kLines);
}

TEST_CASE("a long message is cut to one line, and newlines inside become spaces", "[log]") {
  const CapturedStderr captured;
  const std::string longText(3 * kMaxLineBytes, 'x');
  write(Category::Config, Level::Error, longText);
  PIPESCAN_LOG(Config, Error, "%s", longText.c_str());
  PIPESCAN_LOG(Config, Warning, "two\nlines\r");
  const std::vector<std::string> lines = linesOf(captured.text());
  REQUIRE(lines.size() == 3);
  for (int i = 0; i < 2; ++i) {
    CHECK(lines[i].size() + 1 == kMaxLineBytes);
    CHECK(lines[i].starts_with("pipescand: error: config: xxx"));
    CHECK(lines[i].ends_with("xxx..."));
  }
  CHECK(lines[2] == "pipescand: warning: config: two lines ");
}

TEST_CASE("logging keeps the caller's errno, even when the write fails", "[log]") {
  const CapturedStderr captured;
  // stderr read-only: write(2) fails with EBADF, which must not reach the caller.
  const int readOnly = ::open("/dev/null", O_RDONLY);
  REQUIRE(readOnly >= 0);
  REQUIRE(::dup2(readOnly, STDERR_FILENO) == STDERR_FILENO);
  ::close(readOnly);
  errno = ENOSPC;
  PIPESCAN_LOG(Hardware, Warning, "write failed: %s", std::strerror(ENOSPC));
  CHECK(errno == ENOSPC);
  errno = ENOSPC;
  write(Category::Hardware, Level::Warning, "write failed");
  CHECK(errno == ENOSPC);
}

TEST_CASE("levels and categories read back from their names", "[log]") {
  for (const Level level : kLevels) CHECK(levelFromName(levelName(level)) == level);
  for (const Category category : kCategories) {
    CHECK(categoryFromName(categoryName(category)) == category);
  }
  CHECK(levelName(Level::Warning) == "warning");
  CHECK(categoryName(Category::Tether) == "tether");
  CHECK_FALSE(levelFromName("Warning"));
  CHECK_FALSE(levelFromName("warn"));
  CHECK_FALSE(categoryFromName("tethr"));
  CHECK(static_cast<int>(Level::Error) == 3);  // the syslog priorities journald reads
  CHECK(static_cast<int>(Level::Debug) == 7);
}

}  // namespace
}  // namespace pipescan::log
