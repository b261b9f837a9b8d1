#include "io/image_description.h"

namespace pipescan::io {

namespace {

const char* depthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_8S:
      return "signed 8-bit";
    case CV_16U:
      return "16-bit";
    case CV_16S:
      return "signed 16-bit";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    default:
      return "unusual-depth";
  }
}

}  // namespace

std::string describeImage(const cv::Mat& image) {
  if (image.empty()) return "empty";
  const int channels = image.channels();
  return std::to_string(image.cols) + "x" + std::to_string(image.rows) + " " +
         depthName(image.depth()) + " " +
         (channels == 1 ? std::string("single-channel") : std::to_string(channels) + "-channel");
}

}  // namespace pipescan::io
