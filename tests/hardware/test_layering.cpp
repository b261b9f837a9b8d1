// The module chain (README "Layout", docs/architecture.md) as a test: a module includes only the
// modules before it. Here the runtime's lower modules: source/ and hardware/ know neither the
// pipeline nor the config, and the pipeline knows no config (the daemon's edge converts it,
// daemon/options_from_config.h). Reads the tree this test was built from.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace {

namespace fs = std::filesystem;

// The checkout this file is in: tests/hardware/test_layering.cpp -> the repository root.
fs::path sourceRoot() {
  return fs::path(__FILE__).parent_path().parent_path().parent_path();
}

// Every #include "..." or <...> of the module's public headers and its sources.
struct Include {
  fs::path file;
  int line = 0;
  std::string target;
};

std::vector<Include> includesOf(const fs::path& root, const std::string& module) {
  static const std::regex directive(R"(^\s*#\s*include\s*[<"]([^">]+)[">])");
  std::vector<Include> found;
  for (const fs::path& dir : {root / "include" / "pipescan" / module, root / "src" / module}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      std::ifstream in(entry.path());
      std::string text;
      int number = 0;
      while (std::getline(in, text)) {
        ++number;
        std::smatch match;
        if (std::regex_search(text, match, directive)) {
          found.push_back({entry.path(), number, match[1].str()});
        }
      }
    }
  }
  return found;
}

// "pipescan/config/daemon_config.h" and the private "config/toml_reader.h" both belong to config.
bool belongsTo(const std::string& target, const std::string& module) {
  return target.rfind("pipescan/" + module + "/", 0) == 0 || target.rfind(module + "/", 0) == 0;
}

// The includes of `module` that name one of `forbidden`, as "FILE:LINE includes TARGET" lines.
std::vector<std::string> violations(const std::string& module,
                                    const std::vector<std::string>& forbidden) {
  const fs::path root = sourceRoot();
  std::vector<std::string> found;
  for (const Include& include : includesOf(root, module)) {
    for (const std::string& other : forbidden) {
      if (belongsTo(include.target, other)) {
        found.push_back(fs::relative(include.file, root).string() + ":" +
                        std::to_string(include.line) + " includes " + include.target);
      }
    }
  }
  return found;
}

}  // namespace

TEST_CASE("The tree this test reads is the one with the modules' sources") {
  REQUIRE(fs::is_directory(sourceRoot() / "include" / "pipescan" / "hardware"));
  REQUIRE(fs::is_directory(sourceRoot() / "src" / "source"));
  // And the scan finds includes at all (a scanner that finds nothing passes everything).
  CHECK(includesOf(sourceRoot(), "hardware").size() > 20);
  CHECK_FALSE(violations("daemon", {"config"}).empty());  // the edge does include the config
}

TEST_CASE("source and hardware include neither the pipeline nor the config") {
  for (const std::string module : {"source", "hardware"}) {
    INFO(module);
    const std::vector<std::string> found = violations(module, {"pipeline", "config", "daemon"});
    for (const std::string& line : found) UNSCOPED_INFO(line);
    CHECK(found.empty());
  }
  // source/ comes before hardware/: the cameras' source builds on the interface, not back.
  CHECK(violations("source", {"hardware"}).empty());
}

TEST_CASE("The pipeline includes no config: its options come from the daemon's edge") {
  const std::vector<std::string> found = violations("pipeline", {"config", "daemon"});
  for (const std::string& line : found) UNSCOPED_INFO(line);
  CHECK(found.empty());
}
