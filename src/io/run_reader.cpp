#include "pipescan/io/run_reader.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "io/frames_csv.h"
#include "io/image_description.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"

namespace pipescan::io {

namespace {

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";

// A field or line as a message quotes it: at most 80 characters, control bytes shown as '?', so
// a binary file named frames.csv gives a readable message.
std::string quote(std::string_view text) {
  constexpr std::size_t kMaxChars = 80;
  std::string result = "'";
  for (std::size_t i = 0; i < text.size() && i < kMaxChars; ++i) {
    const unsigned char character = static_cast<unsigned char>(text[i]);
    result += character < 0x20 || character == 0x7f ? '?' : text[i];
  }
  if (text.size() > kMaxChars) result += "...";
  return result + "'";
}

void stripCarriageReturn(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

bool isBlank(std::string_view line) {
  return line.find_first_not_of(" \t") == line.npos;
}

bool parseInteger(std::string_view field, std::int64_t& value) {
  const char* const end = field.data() + field.size();
  const std::from_chars_result result = std::from_chars(field.data(), end, value);
  return !field.empty() && result.ec == std::errc() && result.ptr == end;
}

// Non-blank lines after the header, counted by a byte scan (a million rows take ~0.1 s).
std::int64_t countDataRows(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 1 << 16> buffer;
  std::int64_t lines = 0;
  bool lineHasContent = false;
  while (in.read(buffer.data(), buffer.size()) || in.gcount() > 0) {
    const std::streamsize count = in.gcount();
    for (std::streamsize i = 0; i < count; ++i) {
      const char character = buffer[static_cast<std::size_t>(i)];
      if (character == '\n') {
        if (lineHasContent) ++lines;
        lineHasContent = false;
      } else if (character != '\r' && character != ' ' && character != '\t') {
        lineHasContent = true;
      }
    }
  }
  if (lineHasContent) ++lines;
  return std::max<std::int64_t>(0, lines - 1);
}

}  // namespace

RunReader::RunReader(const std::filesystem::path& directory, BadFramePolicy policy)
    : directory_(directory), policy_(policy) {
  std::error_code error;
  if (!std::filesystem::exists(directory_, error)) {
    throw InputError(directory_.string() + ": RUN directory does not exist");
  }
  if (!std::filesystem::is_directory(directory_, error)) {
    throw InputError(directory_.string() + ": is not a directory (expected a RUN directory)");
  }
  const std::filesystem::path rigPath = directory_ / "rig.yaml";
  if (!std::filesystem::exists(rigPath, error)) {
    throw InputError(rigPath.string() + ": is missing; every RUN directory holds its rig.yaml");
  }
  rig_ = loadRig(rigPath);

  const std::filesystem::path indexPath = directory_ / "frames.csv";
  indexName_ = indexPath.string();
  if (!std::filesystem::is_regular_file(indexPath, error)) {
    throw InputError(indexName_ + ": is missing; every RUN directory holds its frames.csv");
  }
  index_.open(indexPath, std::ios::binary);
  if (!index_) throw InputError(indexName_ + ": cannot be opened for reading");
  if (!std::getline(index_, line_)) {
    throw InputError(indexName_ + ": is empty; expected the header line '" +
                     std::string(kFramesCsvHeader) + "'");
  }
  stripCarriageReturn(line_);
  if (line_.starts_with(kByteOrderMark)) line_.erase(0, kByteOrderMark.size());
  const std::string withColourTimes =
      std::string(kFramesCsvHeader) + "," + std::string(kColourTimestampColumn);
  colourTimestamps_ = line_ == withColourTimes;
  if (line_ != kFramesCsvHeader && !colourTimestamps_) {
    throw InputError(indexName_ + ": header is " + quote(line_) + ", expected '" +
                     std::string(kFramesCsvHeader) + "' (or '" + withColourTimes +
                     "' with colour timestamps)");
  }
  frameCount_ = countDataRows(indexPath);
}

std::optional<FrameSet> RunReader::next() {
  while (std::getline(index_, line_)) {
    ++row_;
    // getline stops at the end of the file without a '\n' only on a final, unterminated line.
    const bool unterminated = index_.eof();
    stripCarriageReturn(line_);
    if (isBlank(line_)) continue;
    std::string problem;
    std::optional<std::int64_t> rgbTimestampNs;
    std::optional<FrameSet> frame = readRow(problem, rgbTimestampNs);
    if (frame) {
      lastIndex_ = frame->index;
      lastTimestampNs_ = frame->timestampNs;
      rgbTimestampNs_ = rgbTimestampNs;
      if (rgbTimestampNs) lastRgbTimestampNs_ = rgbTimestampNs;
      return frame;
    }
    std::string message = indexName_ + " row " + std::to_string(row_) + ": " + problem;
    if (unterminated) {
      message += " (this last line has no line end: the recording may have been cut off)";
    }
    if (policy_ == BadFramePolicy::Throw) throw InputError(message);
    ++framesSkipped_;
    lastSkipReason_ = std::move(message);
  }
  if (index_.bad()) {
    throw InputError(indexName_ + ": read error after row " + std::to_string(row_));
  }
  return std::nullopt;
}

std::optional<FrameSet> RunReader::readRow(std::string& problem,
                                           std::optional<std::int64_t>& rgbTimestampNs) const {
  std::array<std::string_view, kFramesCsvFields + 1> fields;
  const std::size_t expected = kFramesCsvFields + (colourTimestamps_ ? 1 : 0);
  const std::string_view line = line_;
  const std::size_t fieldCount =
      static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  if (fieldCount != expected) {
    problem = "expected " + std::to_string(expected) + " comma-separated fields (" +
              std::string(kFramesCsvHeader) +
              (colourTimestamps_ ? "," + std::string(kColourTimestampColumn) : std::string()) +
              "), got " + std::to_string(fieldCount) + ": " + quote(line);
    return std::nullopt;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i < expected; ++i) {
    const std::size_t comma = std::min(line.find(',', start), line.size());
    fields[i] = line.substr(start, comma - start);
    start = comma + 1;
  }

  FrameSet frame;
  const char* const names[] = {"index", "t_ns", "encoder_counts"};
  std::int64_t* const values[] = {&frame.index, &frame.timestampNs, &frame.encoderCounts};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!parseInteger(fields[i], *values[i])) {
      problem = std::string(names[i]) + " " + quote(fields[i]) + " is not a 64-bit integer";
      return std::nullopt;
    }
  }
  if (frame.index < 0) {
    problem = "index " + std::to_string(frame.index) + " is negative; frames count from 0";
    return std::nullopt;
  }
  if (lastIndex_ && frame.index <= *lastIndex_) {
    problem = "index " + std::to_string(frame.index) + " is not after the previous row's " +
              std::to_string(*lastIndex_);
    return std::nullopt;
  }
  if (lastTimestampNs_ && frame.timestampNs <= *lastTimestampNs_) {
    problem = "t_ns " + std::to_string(frame.timestampNs) + " is not after the previous row's " +
              std::to_string(*lastTimestampNs_);
    return std::nullopt;
  }
  if (!loadImage(fields[3], "left", CV_8UC1, rig_.left, frame.left, problem) ||
      !loadImage(fields[4], "right", CV_8UC1, rig_.right, frame.right, problem)) {
    return std::nullopt;
  }
  if (!fields[5].empty() && !loadImage(fields[5], "rgb", CV_8UC3, rig_.rgb, frame.rgb, problem)) {
    return std::nullopt;
  }
  rgbTimestampNs.reset();
  frame.rgbTimestampNs = frame.rgb.empty() ? 0 : frame.timestampNs;
  if (!colourTimestamps_) {
    if (!frame.rgb.empty()) rgbTimestampNs = frame.timestampNs;
    return frame;
  }
  const std::string_view rgbTime = fields[6];
  if (frame.rgb.empty()) {
    if (!rgbTime.empty()) {
      problem = "rgb_t_ns " + quote(rgbTime) + " is given but rgb is empty";
      return std::nullopt;
    }
    return frame;
  }
  std::int64_t value = 0;
  if (!parseInteger(rgbTime, value)) {
    problem = "rgb_t_ns " + quote(rgbTime) + " is not a 64-bit integer (the colour image's time)";
    return std::nullopt;
  }
  if (lastRgbTimestampNs_ && value <= *lastRgbTimestampNs_) {
    problem = "rgb_t_ns " + std::to_string(value) + " is not after the previous colour image's " +
              std::to_string(*lastRgbTimestampNs_);
    return std::nullopt;
  }
  rgbTimestampNs = value;
  frame.rgbTimestampNs = value;
  return frame;
}

bool RunReader::loadImage(std::string_view field, const char* column, int type,
                          const geometry::CameraModel& camera, cv::Mat& image,
                          std::string& problem) const {
  const std::string what = std::string(column) + " image " + quote(field);
  if (field.empty()) {
    problem = std::string(column) + " is empty; every frame needs a " + column + " image";
    return false;
  }
  const std::filesystem::path relative(field);
  if (relative.is_absolute()) {
    problem = what + " is an absolute path; image paths are relative to the RUN directory";
    return false;
  }
  const std::filesystem::path path = directory_ / relative;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    problem = what + " does not exist (looked for " + path.string() + ")";
    return false;
  }
  try {
    // IMREAD_UNCHANGED: a colour PNG where a grey one belongs is an error, not converted.
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) {
    problem = what + " cannot be decoded as an image";
    return false;
  }
  if (image.type() != type || image.cols != camera.widthPx || image.rows != camera.heightPx) {
    const bool isIr = type == CV_8UC1;
    problem = what + " is " + describeImage(image) + ", expected " +
              std::to_string(camera.widthPx) + "x" + std::to_string(camera.heightPx) +
              (isIr ? " 8-bit single-channel (ir_width x ir_height of rig.yaml)"
                    : " 8-bit 3-channel (rgb_width x rgb_height of rig.yaml)");
    image.release();
    return false;
  }
  return true;
}

}  // namespace pipescan::io
