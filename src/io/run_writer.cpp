#include "pipescan/io/run_writer.h"

#include <cerrno>
#include <stdexcept>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "io/frames_csv.h"
#include "io/image_description.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
#include "pipescan/io/run_reader.h"

namespace pipescan::io {

namespace {

constexpr const char* kCameraFolders[] = {"left", "right", "rgb"};

bool isFrameImageName(const std::filesystem::path& name) {
  if (name.extension() != ".png") return false;
  const std::string stem = name.stem().string();
  if (stem.empty()) return false;
  for (const char character : stem) {
    if (character < '0' || character > '9') return false;
  }
  return true;
}

void removeOrThrow(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::remove(path, error);
  if (error) {
    throw std::runtime_error(path.string() + ": cannot be removed (" + error.message() + ")");
  }
}

// Deletes what a previous RunWriter wrote, and only that: the user may keep notes beside it.
void removeRecording(const std::filesystem::path& directory) {
  removeOrThrow(directory / "frames.csv");
  removeOrThrow(directory / "rig.yaml");
  for (const char* folder : kCameraFolders) {
    std::error_code error;
    const std::filesystem::path path = directory / folder;
    if (!std::filesystem::is_directory(path, error)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(path, error)) {
      if (entry.is_regular_file(error) && isFrameImageName(entry.path().filename())) {
        removeOrThrow(entry.path());
      }
    }
    if (error) {
      throw std::runtime_error(path.string() + ": cannot be listed (" + error.message() + ")");
    }
  }
}

void writeImage(const std::filesystem::path& path, const cv::Mat& image) {
  bool written = false;
  std::string reason;
  try {
    // OpenCV's default PNG settings (level 1, run-length strategy) were the fastest of those
    // measured for IR frames and compress them about as well as level 6.
    written = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& exception) {
    reason = " (" + exception.err + ")";
  }
  if (!written) throw std::runtime_error(path.string() + ": cannot be written" + reason);
}

}  // namespace

RunWriter::RunWriter(const std::filesystem::path& directory, const geometry::Rig& rig,
                     bool overwrite, bool colourTimestamps)
    : directory_(directory), rig_(rig), colourTimestamps_(colourTimestamps) {
  // Checked before anything on disk changes, so a bad rig never costs an old recording.
  validateRig(rig_, (directory_ / "rig.yaml").string() + " (not written)");
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(directory_, error);
  if (std::filesystem::exists(status)) {
    if (!std::filesystem::is_directory(status)) {
      throw std::runtime_error(directory_.string() + ": exists and is not a directory");
    }
    const bool empty = std::filesystem::is_empty(directory_, error);
    if (error) {
      throw std::runtime_error(directory_.string() + ": cannot be listed (" + error.message() +
                               ")");
    }
    if (!empty) {
      if (!overwrite) {
        throw std::runtime_error(directory_.string() +
                                 ": is not empty; a RUN is written into a new or empty directory "
                                 "unless overwriting is asked for");
      }
      removeRecording(directory_);
    }
  }
  for (const char* folder : kCameraFolders) {
    std::filesystem::create_directories(directory_ / folder, error);
    if (error) {
      throw std::runtime_error((directory_ / folder).string() + ": cannot be created (" +
                               error.message() + ")");
    }
  }
  saveRig(rig_, directory_ / "rig.yaml");
  const std::filesystem::path indexPath = directory_ / "frames.csv";
  index_.open(indexPath, std::ios::binary | std::ios::trunc);
  if (index_) {
    index_ << kFramesCsvHeader;
    if (colourTimestamps_) index_ << ',' << kColourTimestampColumn;
    index_ << '\n';
    index_.flush();
  }
  if (!index_) {
    throw std::runtime_error(indexPath.string() + ": cannot be written (" +
                             std::error_code(errno, std::generic_category()).message() + ")");
  }
}

void RunWriter::write(const FrameSet& frame, std::optional<std::int64_t> rgbTimestampNs) {
  const auto refuse = [&](const std::string& problem) {
    throw InputError(directory_.string() + ": frame " + std::to_string(frame.index) +
                     " not written: " + problem);
  };
  const auto checkImage = [&](const cv::Mat& image, const geometry::CameraModel& camera, int type,
                              const char* what, const char* expectedKind) {
    if (image.type() != type || image.cols != camera.widthPx || image.rows != camera.heightPx) {
      refuse(std::string(what) + " image is " + describeImage(image) + ", expected " +
             std::to_string(camera.widthPx) + "x" + std::to_string(camera.heightPx) + " " +
             expectedKind + " (the rig's size)");
    }
  };
  checkImage(frame.left, rig_.left, CV_8UC1, "left", "8-bit single-channel");
  checkImage(frame.right, rig_.right, CV_8UC1, "right", "8-bit single-channel");
  if (!frame.rgb.empty()) checkImage(frame.rgb, rig_.rgb, CV_8UC3, "rgb", "8-bit 3-channel");
  if (frame.index < 0) refuse("the index must be >= 0");
  if (lastIndex_ && frame.index <= *lastIndex_) {
    refuse("its index is not after the previous frame's " + std::to_string(*lastIndex_));
  }
  if (lastTimestampNs_ && frame.timestampNs <= *lastTimestampNs_) {
    refuse("its t_ns " + std::to_string(frame.timestampNs) + " is not after the previous frame's " +
           std::to_string(*lastTimestampNs_));
  }
  if (rgbTimestampNs && !colourTimestamps_) {
    refuse("a colour timestamp needs the rgb_t_ns column (a RunWriter with colour timestamps)");
  }
  if (rgbTimestampNs && frame.rgb.empty()) refuse("a colour timestamp without a colour image");
  const std::int64_t rgbTime = rgbTimestampNs.value_or(frame.timestampNs);
  if (colourTimestamps_ && !frame.rgb.empty() && lastRgbTimestampNs_ &&
      rgbTime <= *lastRgbTimestampNs_) {
    refuse("its rgb_t_ns " + std::to_string(rgbTime) +
           " is not after the previous colour image's " + std::to_string(*lastRgbTimestampNs_));
  }

  const std::string name = frameImageName(frame.index);
  writeImage(directory_ / "left" / name, frame.left);
  writeImage(directory_ / "right" / name, frame.right);
  if (!frame.rgb.empty()) writeImage(directory_ / "rgb" / name, frame.rgb);
  index_ << frame.index << ',' << frame.timestampNs << ',' << frame.encoderCounts << ",left/"
         << name << ",right/" << name << ',';
  if (!frame.rgb.empty()) index_ << "rgb/" << name;
  if (colourTimestamps_) {
    index_ << ',';
    if (!frame.rgb.empty()) index_ << rgbTime;
  }
  index_ << '\n';
  index_.flush();
  if (!index_) {
    throw std::runtime_error((directory_ / "frames.csv").string() + ": cannot be written (" +
                             std::error_code(errno, std::generic_category()).message() + ")");
  }
  lastIndex_ = frame.index;
  lastTimestampNs_ = frame.timestampNs;
  if (colourTimestamps_ && !frame.rgb.empty()) lastRgbTimestampNs_ = rgbTime;
  ++framesWritten_;
}

}  // namespace pipescan::io
