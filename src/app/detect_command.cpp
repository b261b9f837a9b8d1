// `pipescan detect IMAGE`: the laser ring found in one image, for tuning on real images.
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/vision/image_ring_tracker.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan detect IMAGE [options]

Finds the laser ring in one image (an IR image, or a colour image's red channel for rigs with a
visible laser) the way the scan core does, and reports the ring centre, radius and how many rays
found the stripe.

options:
  --out FILE          write the points as CSV (ray,clock_deg,x_px,y_px,contrast_dn,width_px,sigma_px)
  --overlay FILE      write a PNG of the image with the found points and the fitted circle
  --rays N            rays per revolution, 1000..12000 (default 3000)
  --min-contrast DN   stripe peak above its background, grey levels (default 18)
  --help              this text
)";

}  // namespace

int runDetectCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("detect", arguments, {"out", "overlay", "rays", "min-contrast"}, {"help"});
  if (line.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  line.requirePositional(1, "one IMAGE");
  const std::string path = line.positional()[0];
  const cv::Mat loaded = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (loaded.empty()) throw InputError(path + ": cannot read the image (missing or not an image)");
  if (loaded.depth() != CV_8U) {
    throw InputError(path + ": expected an 8-bit image, got depth " +
                     std::to_string(loaded.depth()));
  }
  cv::Mat grey;
  if (loaded.channels() == 1) {
    grey = loaded;
  } else if (loaded.channels() >= 3) {
    cv::extractChannel(loaded, grey, 2);  // OpenCV's BGR order: red is channel 2
  } else {
    throw InputError(path + ": expected a grey or colour image, got " +
                     std::to_string(loaded.channels()) + " channels");
  }

  vision::RingTrackerOptions options;
  options.stripe.minContrastDn = line.doubleValue("min-contrast", 18.0, 1.0, 250.0);
  const int rays = static_cast<int>(line.intValue("rays", 3000, 1000, 12000));
  vision::ImageRingTracker tracker(rays, grey.cols, grey.rows, options);
  const bool found = tracker.track(grey);
  int valid = 0;
  for (const auto& hit : tracker.hits()) valid += hit.valid ? 1 : 0;
  if (!found) {
    std::printf("%s: no ring found (%d of %d rays saw a stripe with contrast >= %.0f)\n",
                path.c_str(), valid, rays, options.stripe.minContrastDn);
  } else {
    const auto& circle = tracker.lastCircle();
    std::printf(
        "%s: ring centre (%.2f, %.2f) px, radius %.2f px, %d of %d rays (%.1f %%), "
        "circle residual %.2f px\n",
        path.c_str(), circle.centre.x(), circle.centre.y(), circle.radius, valid, rays,
        100.0 * valid / rays, circle.robustScale);
  }

  if (const auto csvPath = line.value("out")) {
    std::ofstream csv(*csvPath);
    if (!csv) throw InputError(*csvPath + ": cannot open for writing");
    csv << "ray,clock_deg,x_px,y_px,contrast_dn,width_px,sigma_px\n";
    for (int ray = 0; ray < rays; ++ray) {
      const auto& hit = tracker.hits()[static_cast<std::size_t>(ray)];
      if (!hit.valid) continue;
      const Eigen::Vector2f point = tracker.hitPointPx(ray);
      csv << ray << ',' << 360.0 * ray / rays << ',' << point.x() << ',' << point.y() << ','
          << hit.contrastDn << ',' << hit.widthPx << ',' << hit.sigmaPx << '\n';
    }
    if (!csv) throw InputError(*csvPath + ": write failed");
  }
  if (const auto overlayPath = line.value("overlay")) {
    cv::Mat overlay;
    cv::cvtColor(grey, overlay, cv::COLOR_GRAY2BGR);
    if (found) {
      const auto& circle = tracker.lastCircle();
      cv::circle(
          overlay,
          cv::Point(static_cast<int>(circle.centre.x()), static_cast<int>(circle.centre.y())),
          static_cast<int>(circle.radius), cv::Scalar(255, 128, 0), 1, cv::LINE_AA);
    }
    for (int ray = 0; ray < rays; ++ray) {
      const auto& hit = tracker.hits()[static_cast<std::size_t>(ray)];
      if (!hit.valid) continue;
      const Eigen::Vector2f point = tracker.hitPointPx(ray);
      const int x = static_cast<int>(point.x() + 0.5f);
      const int y = static_cast<int>(point.y() + 0.5f);
      if (x >= 0 && y >= 0 && x < overlay.cols && y < overlay.rows) {
        overlay.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 255, 0);
      }
    }
    if (!cv::imwrite(*overlayPath, overlay)) throw InputError(*overlayPath + ": cannot write PNG");
  }
  return found ? 0 : 3;
}

}  // namespace pipescan::app
