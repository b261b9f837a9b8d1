// FrameConverter: each device format into FrameSet's 8-bit images, side by side included.
#include <cstdint>
#include <cstring>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "frame_encoding.h"
#include "pipescan/hardware/frame_converter.h"

using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;

namespace {

cv::Mat testGrey(int width, int height) {
  cv::Mat grey(height, width, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(grey, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(grey, grey, cv::Size(5, 5), 1.5);  // like a real image: JPEG-friendly
  return grey;
}

double maxDifference(const cv::Mat& a, const cv::Mat& b) {
  double high = 0.0;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::minMaxLoc(diff.reshape(1), nullptr, &high);
  return high;
}

}  // namespace

TEST_CASE("converter copies GREY exactly, honouring the stride") {
  const cv::Mat grey = testGrey(64, 32);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(80 * 32), 0xee);
  for (int row = 0; row < 32; ++row) std::memcpy(&bytes[row * 80], grey.ptr(row), 64);
  FrameConverter converter({PixelFormat::Grey, 64, 32, 80}, ImageTarget::Grey, false, 8);
  cv::Mat out;
  REQUIRE(converter.convert(bytes.data(), bytes.size(), out, nullptr));
  CHECK(out.type() == CV_8UC1);
  CHECK(maxDifference(out, grey) == 0.0);
  const std::uint8_t* before = out.data;
  REQUIRE(converter.convert(bytes.data(), bytes.size(), out, nullptr));
  CHECK(out.data == before);  // reused, not reallocated
  CHECK_FALSE(converter.convert(bytes.data(), bytes.size() - 100, out, nullptr));  // short frame
}

TEST_CASE("converter shifts Y16 to 8 bits by the configured shift") {
  const cv::Mat grey = testGrey(32, 16);
  for (int shift : {8, 2}) {
    const auto bytes = encodeY16(grey, shift, 0xffff);  // low bits all set: must not leak
    FrameConverter converter({PixelFormat::Y16, 32, 16, 64}, ImageTarget::Grey, false, shift);
    cv::Mat out;
    REQUIRE(converter.convert(bytes.data(), bytes.size(), out, nullptr));
    CHECK(maxDifference(out, grey) == 0.0);
  }
  // 10-bit data read with the default shift 8 loses all but its top 2 bits: documented.
  const auto tenBit = encodeY16(grey, 2, 0);
  FrameConverter defaultShift({PixelFormat::Y16, 32, 16, 64}, ImageTarget::Grey, false, 8);
  cv::Mat out;
  REQUIRE(defaultShift.convert(tenBit.data(), tenBit.size(), out, nullptr));
  double high = 0.0;
  cv::minMaxLoc(out, nullptr, &high);
  CHECK(high <= 3.0);
}

TEST_CASE("converter turns YUYV into BGR and grey") {
  cv::Mat bgr(24, 32, CV_8UC3, cv::Scalar(40, 120, 200));
  bgr(cv::Rect(0, 0, 16, 24)).setTo(cv::Scalar(128, 128, 128));
  const auto bytes = encodeYuyv(bgr);
  FrameConverter colour({PixelFormat::Yuyv, 32, 24, 64}, ImageTarget::Bgr, false, 8);
  cv::Mat out;
  REQUIRE(colour.convert(bytes.data(), bytes.size(), out, nullptr));
  CHECK(out.type() == CV_8UC3);
  CHECK(maxDifference(out, bgr) <= 3.0);  // 8-bit limited-range round trip
  FrameConverter grey({PixelFormat::Yuyv, 32, 24, 64}, ImageTarget::Grey, false, 8);
  cv::Mat luma;
  REQUIRE(grey.convert(bytes.data(), bytes.size(), luma, nullptr));
  CHECK(luma.type() == CV_8UC1);
}

TEST_CASE("converter decodes MJPG and rejects a corrupt or wrong-sized JPEG") {
  cv::Mat bgr;
  cv::cvtColor(testGrey(64, 48), bgr, cv::COLOR_GRAY2BGR);
  const auto bytes = encodeMjpg(bgr, 95);
  FrameConverter converter({PixelFormat::Mjpg, 64, 48, 0}, ImageTarget::Bgr, false, 8);
  cv::Mat out;
  REQUIRE(converter.convert(bytes.data(), bytes.size(), out, nullptr));
  CHECK(out.type() == CV_8UC3);
  CHECK(cv::norm(out, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3) < 2.0);
  std::vector<std::uint8_t> garbage(500, 0x42);
  CHECK_FALSE(converter.convert(garbage.data(), garbage.size(), out, nullptr));
  FrameConverter otherSize({PixelFormat::Mjpg, 128, 48, 0}, ImageTarget::Bgr, false, 8);
  CHECK_FALSE(otherSize.convert(bytes.data(), bytes.size(), out, nullptr));
}

TEST_CASE("converter splits a side-by-side stereo frame into left and right") {
  const cv::Mat left = testGrey(40, 20);
  const cv::Mat right = 255 - left;
  const cv::Mat both = sideBySide(left, right);
  SECTION("GREY") {
    const auto bytes = encodeGrey(both);
    FrameConverter converter({PixelFormat::Grey, 80, 20, 80}, ImageTarget::Grey, true, 8);
    cv::Mat a, b;
    REQUIRE(converter.convert(bytes.data(), bytes.size(), a, &b));
    CHECK(converter.outputWidth() == 40);
    CHECK(maxDifference(a, left) == 0.0);
    CHECK(maxDifference(b, right) == 0.0);
  }
  SECTION("Y16") {
    const auto bytes = encodeY16(both);
    FrameConverter converter({PixelFormat::Y16, 80, 20, 160}, ImageTarget::Grey, true, 8);
    cv::Mat a, b;
    REQUIRE(converter.convert(bytes.data(), bytes.size(), a, &b));
    CHECK(maxDifference(a, left) == 0.0);
    CHECK(maxDifference(b, right) == 0.0);
  }
}
