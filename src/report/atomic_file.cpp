#include "pipescan/report/atomic_file.h"

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace pipescan::report {

std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  return temporary;
}

namespace {

void renameOver(const std::filesystem::path& temporary, const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw std::runtime_error("cannot replace " + path.string() + ": " + error.message());
  }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path temporary = temporaryPathFor(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw std::runtime_error("cannot write " + temporary.string() + " (disk full?)");
    }
  }
  renameOver(temporary, path);
}

void copyFileAtomically(const std::filesystem::path& source,
                        const std::filesystem::path& destination) {
  const std::filesystem::path temporary = temporaryPathFor(destination);
  std::error_code error;
  std::filesystem::copy_file(source, temporary, std::filesystem::copy_options::overwrite_existing,
                             error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw std::runtime_error("cannot copy " + source.string() + " to " + temporary.string() + ": " +
                             error.message());
  }
  renameOver(temporary, destination);
}

}  // namespace pipescan::report
