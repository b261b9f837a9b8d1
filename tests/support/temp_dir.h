#pragma once

#include <filesystem>
#include <string>

namespace pipescan::testing {

/// A fresh directory under the system temp dir, removed with everything in it on destruction.
/// Bound to the test that creates it.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "pipescan-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace pipescan::testing
