#include "pipescan/calibration/image_set.h"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipescan/common/input_error.h"

namespace pipescan::calibration {

namespace {

bool isImageFile(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* const kExtensions[] = {".png", ".jpg",  ".jpeg", ".bmp",
                                            ".tif", ".tiff", ".pgm",  ".ppm"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions),
                     [&](const char* known) { return extension == known; });
}

// A capture key: the last run of digits of the stem without leading zeros ("0012" -> "12"),
// or the whole stem when it has none. Numeric keys sort by value.
struct CaptureKey {
  bool numeric = false;
  std::string text;

  bool operator<(const CaptureKey& other) const {
    if (numeric != other.numeric) return numeric;  // numbered captures first
    if (numeric && text.size() != other.text.size()) return text.size() < other.text.size();
    return text < other.text;
  }
};

CaptureKey keyOf(const std::filesystem::path& path) {
  const std::string stem = path.stem().string();
  std::size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  if (end == 0) return {false, stem};
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  std::string digits = stem.substr(begin, end - begin);
  const std::size_t firstNonZero = digits.find_first_not_of('0');
  digits = firstNonZero == std::string::npos ? "0" : digits.substr(firstNonZero);
  return {true, digits};
}

cv::Mat readImage(const std::filesystem::path& path) {
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    throw InputError("cannot read image '" + path.string() +
                     "' (missing, unreadable or not an image)");
  }
  if (image.depth() != CV_8U) {
    throw InputError("image '" + path.string() +
                     "' is not 8-bit; calibration reads 8-bit grey or colour images");
  }
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  if (image.channels() != 1 && image.channels() != 3) {
    throw InputError("image '" + path.string() + "' has " + std::to_string(image.channels()) +
                     " channels; calibration reads grey or colour images");
  }
  return image;
}

}  // namespace

std::vector<std::filesystem::path> listImages(const std::string& spec, const std::string& option) {
  std::vector<std::filesystem::path> files;
  std::error_code error;
  if (spec.find_first_of("*?[") != std::string::npos) {
    glob_t matches{};
    const int status = ::glob(spec.c_str(), 0, nullptr, &matches);
    if (status == 0) {
      for (std::size_t i = 0; i < matches.gl_pathc; ++i) {
        const std::filesystem::path path(matches.gl_pathv[i]);
        if (std::filesystem::is_regular_file(path, error)) files.push_back(path);
      }
    }
    ::globfree(&matches);
    if (files.empty()) throw InputError("--" + option + " '" + spec + "' matches no files");
  } else if (std::filesystem::is_directory(spec, error)) {
    for (const auto& entry : std::filesystem::directory_iterator(spec, error)) {
      if (entry.is_regular_file(error) && isImageFile(entry.path())) files.push_back(entry.path());
    }
    if (files.empty()) {
      throw InputError("--" + option + " '" + spec +
                       "' is a directory without image files (png, jpg, bmp, tif, pgm, ppm)");
    }
  } else if (std::filesystem::is_regular_file(spec, error)) {
    files.emplace_back(spec);
  } else {
    throw InputError("--" + option + " '" + spec +
                     "' is neither a directory, nor an image file, nor a pattern (* ? [...])");
  }
  std::sort(files.begin(), files.end());
  return files;
}

PairingMode parsePairingMode(const std::string& text) {
  if (text == "name") return PairingMode::ByName;
  if (text == "index") return PairingMode::ByIndex;
  throw InputError(
      "--pair must be 'name' (match files by the number in their names) or 'index' "
      "(match the i-th files), got '" +
      text + "'");
}

std::vector<CaptureFiles> matchCaptures(const std::vector<std::filesystem::path>& left,
                                        const std::vector<std::filesystem::path>& right,
                                        const std::vector<std::filesystem::path>& rgb,
                                        PairingMode mode) {
  using Slot = std::optional<std::filesystem::path> CaptureFiles::*;
  const std::pair<const std::vector<std::filesystem::path>*, Slot> cameras[] = {
      {&left, &CaptureFiles::left}, {&right, &CaptureFiles::right}, {&rgb, &CaptureFiles::rgb}};
  const char* const names[] = {"left", "right", "rgb"};
  std::vector<CaptureFiles> captures;
  if (mode == PairingMode::ByIndex) {
    for (int c = 0; c < 3; ++c) {
      const std::size_t count = cameras[c].first->size();
      if (count != 0 && count != left.size()) {
        throw InputError("--pair index needs as many images from each camera: --left has " +
                         std::to_string(left.size()) + ", --" + names[c] + " has " +
                         std::to_string(count));
      }
    }
    captures.resize(left.size());
    for (int c = 0; c < 3; ++c) {
      for (std::size_t i = 0; i < cameras[c].first->size(); ++i) {
        captures[i].*cameras[c].second = (*cameras[c].first)[i];
      }
    }
  } else {
    std::map<CaptureKey, CaptureFiles> byKey;
    for (int c = 0; c < 3; ++c) {
      for (const std::filesystem::path& path : *cameras[c].first) {
        CaptureFiles& capture = byKey[keyOf(path)];
        std::optional<std::filesystem::path>& slot = capture.*cameras[c].second;
        if (slot) {
          throw InputError("--" + std::string(names[c]) + ": '" + slot->string() + "' and '" +
                           path.string() +
                           "' have the same capture number; pair by name needs "
                           "one file per number and camera (or use --pair index)");
        }
        slot = path;
      }
    }
    for (auto& [key, capture] : byKey) captures.push_back(std::move(capture));
  }
  for (CaptureFiles& capture : captures) {
    const auto& first = capture.left ? capture.left : capture.right ? capture.right : capture.rgb;
    capture.name = first ? first->stem().string() : std::string();
  }
  return captures;
}

std::vector<CaptureDetections> detectCaptures(
    const std::vector<CaptureFiles>& captures, const BoardDetector& detector,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<CaptureDetections> detections;
  detections.reserve(captures.size());
  for (const CaptureFiles& files : captures) {
    CaptureDetections capture;
    capture.name = files.name;
    if (files.left) capture.left = detector.detect(readImage(*files.left));
    if (files.right) capture.right = detector.detect(readImage(*files.right));
    if (files.rgb) capture.rgb = detector.detect(readImage(*files.rgb));
    detections.push_back(std::move(capture));
    if (progress) progress(detections.size(), captures.size());
  }
  return detections;
}

}  // namespace pipescan::calibration
