#include "pipescan/io/rig_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <opencv2/core.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::io {

namespace {

// stereoCalibrate returns R orthonormal to ~1e-15; a hand-typed or truncated matrix with 6+
// significant digits still passes, a wrong matrix (scaled, sheared, reflected) does not.
constexpr double kRotationTolerance = 1e-6;
// A laser-plane normal closer than this to unit length is kept bit-exact (save/load round trip);
// a longer or shorter one is normalised.
constexpr double kUnitNormalTolerance = 1e-12;

std::string formatNumber(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value + 0.0;  // -0 (as -R^T T gives it) reads as a sign that is not there
  return out.str();
}

std::string formatVector(const Eigen::Vector3d& vector) {
  return "(" + formatNumber(vector.x()) + " " + formatNumber(vector.y()) + " " +
         formatNumber(vector.z()) + ")";
}

[[noreturn]] void fail(const std::string& source, const std::string& key,
                       const std::string& problem) {
  throw InputError(source + ": key '" + key + "' " + problem);
}

// ---- Checks of values, shared by loadRig (after parsing) and validateRig (rigs built in code).
// Each bound is what a working rig of this kind physically can be, with a wide margin: they
// catch a wrong file, unit or frame, not a slightly poor calibration (rig_file.h lists them).

// Image sizes: the config's V4L2 minimum, and 16384 px (a 268 MB 8-bit image) beyond every
// sensor a crawler carries; an absurd size otherwise ends in a failed allocation far from here.
constexpr int kMinImagePx = 16;
constexpr int kMaxImagePx = 16384;
// Focal length per image width: 0.1 is a pinhole field of view of 157 deg (beyond it a lens is
// a fisheye, which this model does not describe), 20 one of 2.9 deg (a telephoto no pipe camera
// uses). Pixels are square to a few percent: fy / fx beyond 2 is a typo or swapped values.
constexpr double kMinFocalPerWidth = 0.1;
constexpr double kMaxFocalPerWidth = 20.0;
constexpr double kMaxPixelAspect = 2.0;
// Radial distortion moves the image corner by a factor r_d / r (distorted / undistorted
// normalised radius): about 0.6..1.1 for real lenses in this model (the simulator's 0.77..0.94).
// Beyond 1/4..4 the polynomial describes no lens (all k = 1e300 gives 1e100).
constexpr double kMaxRadialScale = 4.0;
// Samples of the radial polynomial's slope from the centre to the corner's undistorted radius.
constexpr int kRadialSamples = 4000;
// Decentring (p1, p2) is a small correction: it moves the corner by ~3 |p| r^2, here at most
// 10 % of the corner's radius (real lenses: well under 1 %).
constexpr double kMaxTangentialShare = 0.1;
// A horizontal stereo pair: the right camera turned at most 30 deg against the left, its centre
// 5..1000 mm away (a crawler's stereo head) within 30 deg of the left camera's +x axis, as
// geometry::StereoRectification requires.
constexpr double kMaxStereoRotationDeg = 30.0;
constexpr double kMinBaselineMm = 5.0;
constexpr double kMaxBaselineMm = 1000.0;
constexpr double kMaxBaselineOffAxisDeg = 30.0;
// The colour camera colours the ring the left camera sees ahead: it faces forward too (turned
// less than 90 deg) and sits on the same crawler (within 1000 mm).
constexpr double kMaxColourRotationDeg = 90.0;
constexpr double kMaxColourOffsetMm = 1000.0;
// The laser sheet stands across the pipe, seen by cameras looking along it: tilted at most
// 45 deg from the image plane, and crossing the optical axis 10..10000 mm ahead.
constexpr double kMaxLaserTiltDeg = 45.0;
constexpr double kMinLaserDistanceMm = 10.0;
constexpr double kMaxLaserDistanceMm = 10000.0;
// A wheel of 10 m circumference or a pipe of 10 m diameter is no crawler's: a unit slip.
constexpr double kMaxWheelCircumferenceMm = 10000.0;
constexpr double kMinNominalDiameterMm = 10.0;
constexpr double kMaxNominalDiameterMm = 10000.0;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

void checkImageSize(const std::string& source, const char* key, int valuePx) {
  if (valuePx < kMinImagePx || valuePx > kMaxImagePx) {
    fail(source, key,
         "must be " + std::to_string(kMinImagePx) + ".." + std::to_string(kMaxImagePx) +
             " (image size, px), got " + std::to_string(valuePx));
  }
}

void checkFinite(const std::string& source, const char* key, const char* what, double value) {
  if (!std::isfinite(value)) {
    fail(source, key,
         std::string("holds a non-finite ") + what + " (" + formatNumber(value) +
             "); every value must be a finite number");
  }
}

void checkFocalLengths(const std::string& source, const geometry::CameraModel& camera,
                       const char* key) {
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    fail(source, key,
         "must have positive focal lengths fx, fy (px), got fx " + formatNumber(camera.fx) +
             ", fy " + formatNumber(camera.fy));
  }
  const double minPx = kMinFocalPerWidth * camera.widthPx;
  const double maxPx = kMaxFocalPerWidth * camera.widthPx;
  if (camera.fx < minPx || camera.fx > maxPx) {
    fail(source, key,
         "must have fx " + formatNumber(kMinFocalPerWidth) + ".." +
             formatNumber(kMaxFocalPerWidth) + " times the image width, " + formatNumber(minPx) +
             ".." + formatNumber(maxPx) + " px for " + std::to_string(camera.widthPx) +
             " px (a field of view of 157..2.9 deg), got fx " + formatNumber(camera.fx));
  }
  if (camera.fy < camera.fx / kMaxPixelAspect || camera.fy > camera.fx * kMaxPixelAspect) {
    fail(source, key,
         "must have fy 0.5..2 times fx (pixels are square to a few percent), got fx " +
             formatNumber(camera.fx) + ", fy " + formatNumber(camera.fy));
  }
}

void checkPrincipalPoint(const std::string& source, const geometry::CameraModel& camera,
                         const char* key) {
  // A principal point off the image means swapped sizes, wrong units or a failed calibration.
  if (!(camera.cx >= 0.0 && camera.cx < camera.widthPx && camera.cy >= 0.0 &&
        camera.cy < camera.heightPx)) {
    fail(source, key,
         "has its principal point (cx " + formatNumber(camera.cx) + ", cy " +
             formatNumber(camera.cy) + ") outside the " + std::to_string(camera.widthPx) + "x" +
             std::to_string(camera.heightPx) +
             " image; expected 0 <= cx < width, 0 <= cy < height");
  }
}

// The distorted normalised radius of the image corner farthest from the principal point.
double cornerRadius(const geometry::CameraModel& camera) {
  const double w = camera.widthPx - 1.0;
  const double h = camera.heightPx - 1.0;
  double radius = 0.0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                        Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    radius = std::max(radius, camera.pixelToNormalized(corner).norm());
  }
  return radius;
}

std::string radialTerms(const geometry::Distortion& d) {
  return "k1 " + formatNumber(d.k1) + ", k2 " + formatNumber(d.k2) + ", k3 " + formatNumber(d.k3);
}

// The radial model r_d(r) = r (1 + k1 r^2 + k2 r^4 + k3 r^6) must rise monotonically from the
// centre to the image corner, so that every pixel has exactly one ray (undistortion converges),
// and scale the corner by at most kMaxRadialScale either way. Returns the corner's undistorted
// radius r.
double checkRadialDistortion(const std::string& source, const geometry::CameraModel& camera,
                             const char* key) {
  const geometry::Distortion& d = camera.distortion;
  const auto distortedRadius = [&d](double r) {
    const double r2 = r * r;
    return r * (1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3)));
  };
  const double corner = cornerRadius(camera);
  const double farthest = kMaxRadialScale * corner;  // beyond: scaled below 1/kMaxRadialScale
  double previous = 0.0;
  for (int i = 1; i <= kRadialSamples; ++i) {
    const double r = farthest * i / kRadialSamples;
    const double r2 = r * r;
    const double slope = 1.0 + r2 * (3.0 * d.k1 + r2 * (5.0 * d.k2 + r2 * 7.0 * d.k3));
    if (!(slope > 0.0)) {
      fail(source, key,
           "folds the lens model back at the normalised radius " + formatNumber(r) +
               " (distorted " + formatNumber(distortedRadius(r)) +
               "), inside the image (its corner at distorted radius " + formatNumber(corner) +
               "); k1 k2 k3 must keep r (1 + k1 r^2 + k2 r^4 + k3 r^6) increasing over the "
               "image, got " +
               radialTerms(d));
    }
    if (distortedRadius(r) >= corner) {
      // Bisect for the corner's undistorted radius: r_d rises monotonically on [previous, r].
      double low = previous;
      double high = r;
      for (int step = 0; step < 100 && low < high; ++step) {
        const double middle = 0.5 * (low + high);
        if (middle <= low || middle >= high) break;
        (distortedRadius(middle) < corner ? low : high) = middle;
      }
      const double scale = corner / high;
      if (!(scale <= kMaxRadialScale)) {
        fail(source, key,
             "scales the image corner's radius by " + formatNumber(scale) +
                 " (distorted / undistorted); a lens stays within " +
                 formatNumber(1.0 / kMaxRadialScale) + ".." + formatNumber(kMaxRadialScale) +
                 ", got " + radialTerms(d));
      }
      return high;
    }
    previous = r;
  }
  fail(source, key,
       "scales the image corner's radius by less than " + formatNumber(1.0 / kMaxRadialScale) +
           " (distorted / undistorted); a lens stays within " +
           formatNumber(1.0 / kMaxRadialScale) + ".." + formatNumber(kMaxRadialScale) + ", got " +
           radialTerms(d));
}

void checkTangentialDistortion(const std::string& source, const geometry::CameraModel& camera,
                               const char* key, double cornerUndistorted) {
  const geometry::Distortion& d = camera.distortion;
  const double share = 3.0 * std::hypot(d.p1, d.p2) * cornerUndistorted;
  if (!(share <= kMaxTangentialShare)) {
    fail(source, key,
         "has tangential terms that move the image corner by " + formatNumber(100.0 * share) +
             " % of its radius (3 |p| r); decentring is a small correction, at most " +
             formatNumber(100.0 * kMaxTangentialShare) + " %, got p1 " + formatNumber(d.p1) +
             ", p2 " + formatNumber(d.p2));
  }
}

void checkCamera(const std::string& source, const geometry::CameraModel& camera,
                 const char* matrixKey, const char* distortionKey) {
  checkFinite(source, matrixKey, "fx", camera.fx);
  checkFinite(source, matrixKey, "fy", camera.fy);
  checkFinite(source, matrixKey, "cx", camera.cx);
  checkFinite(source, matrixKey, "cy", camera.cy);
  checkFocalLengths(source, camera, matrixKey);
  checkPrincipalPoint(source, camera, matrixKey);
  const geometry::Distortion& d = camera.distortion;
  checkFinite(source, distortionKey, "k1", d.k1);
  checkFinite(source, distortionKey, "k2", d.k2);
  checkFinite(source, distortionKey, "p1", d.p1);
  checkFinite(source, distortionKey, "p2", d.p2);
  checkFinite(source, distortionKey, "k3", d.k3);
  const double cornerUndistorted = checkRadialDistortion(source, camera, distortionKey);
  checkTangentialDistortion(source, camera, distortionKey, cornerUndistorted);
}

// Throws unless `r` is a proper rotation; returns its angle, deg.
double checkRotation(const std::string& source, const Eigen::Matrix3d& r, const char* key) {
  if (!r.allFinite()) {
    fail(source, key, "holds a non-finite value; every value must be a finite number");
  }
  if (!geometry::isRotation(r, kRotationTolerance)) {
    const double orthogonality =
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    fail(source, key,
         "must be a rotation matrix (R^T R = I and det R = +1 within " +
             formatNumber(kRotationTolerance) + "), got max |R^T R - I| = " +
             formatNumber(orthogonality) + ", det R = " + formatNumber(r.determinant()));
  }
  return std::acos(std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0)) * kDegPerRad;
}

void checkTranslationFinite(const std::string& source, const Eigen::Vector3d& t, const char* key) {
  if (!t.allFinite()) {
    fail(source, key,
         "holds a non-finite value " + formatVector(t) + "; every value must be a finite number");
  }
}

void checkStereoPose(const std::string& source, const geometry::RigidTransform& rightFromLeft) {
  const double angleDeg = checkRotation(source, rightFromLeft.rotation, "R");
  if (!(angleDeg <= kMaxStereoRotationDeg)) {
    fail(source, "R",
         "turns the right camera by " + formatNumber(angleDeg) +
             " deg against the left; a horizontal stereo pair is turned at most " +
             formatNumber(kMaxStereoRotationDeg) + " deg");
  }
  checkTranslationFinite(source, rightFromLeft.translation, "T");
  // T is the left camera's centre in the right frame; the right camera's centre in the left
  // (rig) frame is -R^T T.
  const Eigen::Vector3d centreMm = rightFromLeft.inverse().translation;
  const double baselineMm = centreMm.norm();
  if (!(baselineMm >= kMinBaselineMm && baselineMm <= kMaxBaselineMm)) {
    fail(source, "T",
         "must place the right camera " + formatNumber(kMinBaselineMm) + ".." +
             formatNumber(kMaxBaselineMm) +
             " mm from the left one (the stereo baseline, |R^T T|), got " +
             formatNumber(baselineMm) + " mm from T = " + formatVector(rightFromLeft.translation));
  }
  const double offAxisDeg =
      std::acos(std::clamp(centreMm.x() / baselineMm, -1.0, 1.0)) * kDegPerRad;
  if (!(offAxisDeg <= kMaxBaselineOffAxisDeg)) {
    fail(source, "T",
         "must place the right camera to the +x side of the left one (a horizontal pair, "
         "baseline within " +
             formatNumber(kMaxBaselineOffAxisDeg) + " deg of +x), got its centre -R^T T = " +
             formatVector(centreMm) + " mm, " + formatNumber(offAxisDeg) + " deg off +x");
  }
}

void checkColourPose(const std::string& source, const geometry::RigidTransform& rgbFromLeft) {
  const double angleDeg = checkRotation(source, rgbFromLeft.rotation, "R3");
  if (!(angleDeg < kMaxColourRotationDeg)) {
    fail(source, "R3",
         "turns the colour camera by " + formatNumber(angleDeg) +
             " deg against the left camera; it must look forward too (less than " +
             formatNumber(kMaxColourRotationDeg) + " deg) to see the ring");
  }
  checkTranslationFinite(source, rgbFromLeft.translation, "T3");
  const double offsetMm = rgbFromLeft.translation.norm();
  if (!(offsetMm <= kMaxColourOffsetMm)) {
    fail(source, "T3",
         "must place the colour camera within " + formatNumber(kMaxColourOffsetMm) +
             " mm of the left camera (on the same crawler), got |T3| = " + formatNumber(offsetMm) +
             " mm");
  }
}

// Throws unless (normal, offset) describes a laser sheet ahead of the left camera; returns
// |normal|.
double checkPlane(const std::string& source, const Eigen::Vector3d& normal, double offset) {
  if (!normal.allFinite() || !std::isfinite(offset)) {
    fail(source, "laser_plane",
         "holds a non-finite value; every value of (a b c d) must be a finite number");
  }
  const double norm = normal.stableNorm();
  if (!(norm > 0.0)) {
    fail(source, "laser_plane",
         "must have a non-zero normal (a b c) in a X + b Y + c Z + d = 0, got (0 0 0)");
  }
  const Eigen::Vector3d unit = normal / norm;
  const double tiltDeg = std::acos(std::min(std::abs(unit.z()), 1.0)) * kDegPerRad;
  if (!(tiltDeg <= kMaxLaserTiltDeg)) {
    fail(source, "laser_plane",
         "is tilted " + formatNumber(tiltDeg) +
             " deg from the left camera's image plane; a laser sheet across the pipe is tilted "
             "at most " +
             formatNumber(kMaxLaserTiltDeg) + " deg (its normal (a b c) near the optical axis z)");
  }
  const double aheadMm = -(offset / norm) / unit.z();
  if (!(aheadMm >= kMinLaserDistanceMm && aheadMm <= kMaxLaserDistanceMm)) {
    fail(source, "laser_plane",
         "must cross the left camera's optical axis " + formatNumber(kMinLaserDistanceMm) + ".." +
             formatNumber(kMaxLaserDistanceMm) +
             " mm in front of it (z = -d / c for a unit normal), got z = " + formatNumber(aheadMm) +
             " mm");
  }
  return norm;
}

void checkOdometry(const std::string& source, int countsPerRev, double circumferenceMm) {
  if (countsPerRev <= 0) {
    fail(source, "encoder_counts_per_rev",
         "must be a positive integer (counts per wheel revolution), got " +
             std::to_string(countsPerRev));
  }
  if (!(circumferenceMm > 0.0 && circumferenceMm <= kMaxWheelCircumferenceMm)) {
    fail(source, "wheel_circumference_mm",
         "must be a positive number up to " + formatNumber(kMaxWheelCircumferenceMm) +
             " (mm), got " + formatNumber(circumferenceMm));
  }
}

void checkNominalDiameter(const std::string& source, double diameterMm) {
  if (!(diameterMm >= kMinNominalDiameterMm && diameterMm <= kMaxNominalDiameterMm)) {
    fail(source, "nominal_diameter_mm",
         "must be a positive number " + formatNumber(kMinNominalDiameterMm) + ".." +
             formatNumber(kMaxNominalDiameterMm) + " (mm), got " + formatNumber(diameterMm));
  }
}

// ---- Parsing of the file.

std::string describe(const cv::FileNode& node) {
  if (node.isInt()) return "the integer " + std::to_string(static_cast<int>(node));
  if (node.isReal()) return "the number " + formatNumber(static_cast<double>(node));
  if (node.isString()) return "the text '" + static_cast<std::string>(node) + "'";
  if (node.isSeq()) return "a sequence of " + std::to_string(node.size()) + " items";
  if (node.isMap()) return "a mapping that is not an opencv-matrix";
  return "an empty value";
}

/// Reads the keys of one rig.yaml, turning every shape and type problem into an InputError.
class RigFileReader {
 public:
  explicit RigFileReader(const std::filesystem::path& path) : source_(path.string()) {
    std::error_code error;
    if (!std::filesystem::exists(path, error)) {
      throw InputError(source_ + ": rig file does not exist");
    }
    if (std::filesystem::is_directory(path, error)) {
      throw InputError(source_ + ": is a directory, expected a rig.yaml file");
    }
    try {
      if (!storage_.open(source_, cv::FileStorage::READ)) {
        throw InputError(source_ + ": cannot be opened for reading");
      }
    } catch (const cv::Exception& exception) {
      throw InputError(source_ +
                       ": is not an OpenCV FileStorage YAML file (a rig.yaml starts with the line "
                       "'%YAML:1.0'; the parser says: " +
                       exception.err + ")");
    }
    const cv::FileNode root = storage_.root();
    if (!root.isMap()) {
      throw InputError(source_ + ": holds no keys, expected the keys of FORMAT.md (ir_width, ...)");
    }
    std::set<std::string> seen;
    for (const cv::FileNode& node : root) {
      if (!seen.insert(node.name()).second) {
        fail(source_, node.name(), "appears more than once; each key must be given once");
      }
    }
  }

  const std::string& source() const { return source_; }

  bool has(const char* key) const { return !storage_[key].empty(); }

  int integer(const char* key, const char* meaning) const {
    const cv::FileNode node = required(key, std::string("an integer (") + meaning + ")");
    if (!node.isInt()) {
      fail(source_, key,
           std::string("must be an integer (") + meaning + "), got " + describe(node));
    }
    return static_cast<int>(node);
  }

  double real(const char* key, const char* meaning) const {
    const cv::FileNode node = required(key, std::string("a number (") + meaning + ")");
    if (!node.isReal() && !node.isInt()) {
      fail(source_, key, std::string("must be a number (") + meaning + "), got " + describe(node));
    }
    const double value = static_cast<double>(node);
    checkFinite(source_, key, "value", value);
    return value;
  }

  /// A rows x cols CV_64F matrix of finite values. With `isVector`, one of rows/cols is 1 and the
  /// transposed shape is accepted as well; the result then has shape rows x cols.
  cv::Mat matrix(const char* key, int rows, int cols, const char* meaning) const {
    const bool isVector = rows == 1 || cols == 1;
    const std::string expected = "a " + std::to_string(rows) + "x" + std::to_string(cols) +
                                 " matrix of doubles (" + meaning + ")";
    const cv::FileNode node = required(key, expected);
    if (!node.isMap() || !node["rows"].isInt() || !node["cols"].isInt() || !node["dt"].isString() ||
        !node["data"].isSeq()) {
      fail(source_, key,
           "must be " + expected + " written as an opencv-matrix (rows, cols, dt, data), got " +
               describe(node));
    }
    const int rowsFound = static_cast<int>(node["rows"]);
    const int colsFound = static_cast<int>(node["cols"]);
    const std::string shapeFound = std::to_string(rowsFound) + "x" + std::to_string(colsFound);
    const std::string dt = static_cast<std::string>(node["dt"]);
    if (dt != "d") {
      fail(source_, key,
           "must be " + expected + ", got a " + shapeFound + " matrix of dt '" + dt +
               "' (expected dt 'd', 64-bit floating point)");
    }
    const bool shapeMatches = (rowsFound == rows && colsFound == cols) ||
                              (isVector && rowsFound == cols && colsFound == rows);
    if (!shapeMatches) fail(source_, key, "must be " + expected + ", got " + shapeFound);
    const std::size_t dataCount = node["data"].size();
    if (dataCount != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
      fail(source_, key,
           "must be " + expected + ", but its data holds " + std::to_string(dataCount) +
               " numbers for " + shapeFound);
    }
    cv::Mat value;
    try {
      node >> value;
    } catch (const cv::Exception& exception) {
      fail(source_, key,
           "must be " + expected + ", but its data does not hold " + shapeFound +
               " numbers (the parser says: " + exception.err + ")");
    }
    if (value.type() != CV_64FC1 || value.rows != rowsFound || value.cols != colsFound) {
      fail(source_, key, "must be " + expected + ", but its data could not be read as such");
    }
    if (value.rows != rows) value = value.t();
    for (int row = 0; row < value.rows; ++row) {
      for (int col = 0; col < value.cols; ++col) {
        const double element = value.at<double>(row, col);
        if (!std::isfinite(element)) {
          fail(source_, key,
               "holds a non-finite value (" + formatNumber(element) + ") at element (" +
                   std::to_string(row) + "," + std::to_string(col) +
                   "); every value must be a finite number");
        }
      }
    }
    return value;
  }

  /// An intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1] (no skew: the camera model has none).
  void intrinsics(const char* key, geometry::CameraModel& camera) const {
    const cv::Mat m = matrix(key, 3, 3, "intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1], px");
    if (m.at<double>(0, 1) != 0.0) {
      fail(source_, key,
           "must have zero skew (element (0,1)), got " + formatNumber(m.at<double>(0, 1)) +
               "; the camera model has no skew term");
    }
    constexpr int kZeroElements[3][2] = {{1, 0}, {2, 0}, {2, 1}};
    for (const auto& element : kZeroElements) {
      const double value = m.at<double>(element[0], element[1]);
      if (value != 0.0) {
        fail(source_, key,
             "must be [fx 0 cx; 0 fy cy; 0 0 1], got element (" + std::to_string(element[0]) + "," +
                 std::to_string(element[1]) + ") = " + formatNumber(value));
      }
    }
    if (m.at<double>(2, 2) != 1.0) {
      fail(source_, key,
           "must be [fx 0 cx; 0 fy cy; 0 0 1], got element (2,2) = " +
               formatNumber(m.at<double>(2, 2)));
    }
    camera.fx = m.at<double>(0, 0);
    camera.fy = m.at<double>(1, 1);
    camera.cx = m.at<double>(0, 2);
    camera.cy = m.at<double>(1, 2);
  }

  geometry::Distortion distortion(const char* key) const {
    const cv::Mat d = matrix(key, 1, 5, "distortion k1 k2 p1 p2 k3");
    return {d.at<double>(0, 0), d.at<double>(0, 1), d.at<double>(0, 2), d.at<double>(0, 3),
            d.at<double>(0, 4)};
  }

  Eigen::Matrix3d rotation(const char* key, const char* meaning) const {
    const cv::Mat r = matrix(key, 3, 3, meaning);
    Eigen::Matrix3d rotation;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) rotation(row, col) = r.at<double>(row, col);
    }
    return rotation;
  }

  Eigen::Vector3d translation(const char* key, const char* meaning) const {
    const cv::Mat t = matrix(key, 3, 1, meaning);
    return {t.at<double>(0, 0), t.at<double>(1, 0), t.at<double>(2, 0)};
  }

 private:
  cv::FileNode required(const char* key, const std::string& expected) const {
    const cv::FileNode node = storage_[key];
    if (node.empty()) fail(source_, key, "is missing (expected " + expected + ")");
    return node;
  }

  std::string source_;
  cv::FileStorage storage_;
};

cv::Mat toMat(const Eigen::Matrix3d& matrix) {
  cv::Mat result(3, 3, CV_64FC1);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) result.at<double>(row, col) = matrix(row, col);
  }
  return result;
}

cv::Mat toMat(const Eigen::Vector3d& vector) {
  return (cv::Mat_<double>(3, 1) << vector.x(), vector.y(), vector.z());
}

cv::Mat distortionMat(const geometry::Distortion& d) {
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

std::string systemError(int errorNumber) {
  return std::error_code(errorNumber, std::generic_category()).message();
}

}  // namespace

void validateRig(const geometry::Rig& rig, const std::string& source) {
  checkImageSize(source, "ir_width", rig.left.widthPx);
  checkImageSize(source, "ir_height", rig.left.heightPx);
  if (rig.right.widthPx != rig.left.widthPx || rig.right.heightPx != rig.left.heightPx) {
    fail(source, "ir_width",
         "is shared by both IR cameras, but the left is " + std::to_string(rig.left.widthPx) + "x" +
             std::to_string(rig.left.heightPx) + " px and the right " +
             std::to_string(rig.right.widthPx) + "x" + std::to_string(rig.right.heightPx) + " px");
  }
  checkImageSize(source, "rgb_width", rig.rgb.widthPx);
  checkImageSize(source, "rgb_height", rig.rgb.heightPx);
  checkCamera(source, rig.left, "M1", "D1");
  checkCamera(source, rig.right, "M2", "D2");
  checkCamera(source, rig.rgb, "M3", "D3");
  checkStereoPose(source, rig.rightFromLeft);
  checkColourPose(source, rig.rgbFromLeft);
  checkOdometry(source, rig.encoderCountsPerRev, rig.wheelCircumferenceMm);
  if (rig.laserPlane) checkPlane(source, rig.laserPlane->normal, rig.laserPlane->offset);
  if (rig.nominalDiameterMm) checkNominalDiameter(source, *rig.nominalDiameterMm);
}

geometry::Rig loadRig(const std::filesystem::path& path) {
  const RigFileReader file(path);
  geometry::Rig rig;
  const int irWidthPx = file.integer("ir_width", "IR image width, px");
  const int irHeightPx = file.integer("ir_height", "IR image height, px");
  const int rgbWidthPx = file.integer("rgb_width", "colour image width, px");
  const int rgbHeightPx = file.integer("rgb_height", "colour image height, px");
  checkImageSize(file.source(), "ir_width", irWidthPx);
  checkImageSize(file.source(), "ir_height", irHeightPx);
  checkImageSize(file.source(), "rgb_width", rgbWidthPx);
  checkImageSize(file.source(), "rgb_height", rgbHeightPx);
  rig.left.widthPx = rig.right.widthPx = irWidthPx;
  rig.left.heightPx = rig.right.heightPx = irHeightPx;
  rig.rgb.widthPx = rgbWidthPx;
  rig.rgb.heightPx = rgbHeightPx;

  file.intrinsics("M1", rig.left);
  rig.left.distortion = file.distortion("D1");
  file.intrinsics("M2", rig.right);
  rig.right.distortion = file.distortion("D2");
  rig.rightFromLeft.rotation =
      file.rotation("R", "rotation of the right camera: X_right = R X_left + T");
  rig.rightFromLeft.translation = file.translation("T", "right camera translation tx ty tz, mm");
  file.intrinsics("M3", rig.rgb);
  rig.rgb.distortion = file.distortion("D3");
  rig.rgbFromLeft.rotation =
      file.rotation("R3", "rotation of the colour camera: X_rgb = R3 X_left + T3");
  rig.rgbFromLeft.translation = file.translation("T3", "colour camera translation tx ty tz, mm");

  rig.encoderCountsPerRev =
      file.integer("encoder_counts_per_rev", "decoded encoder counts per wheel revolution");
  rig.wheelCircumferenceMm =
      file.real("wheel_circumference_mm", "odometry wheel circumference, mm");

  if (file.has("laser_plane")) {
    const cv::Mat plane =
        file.matrix("laser_plane", 1, 4, "plane a b c d: a X + b Y + c Z + d = 0, mm");
    const Eigen::Vector3d normal(plane.at<double>(0, 0), plane.at<double>(0, 1),
                                 plane.at<double>(0, 2));
    const double offsetMm = plane.at<double>(0, 3);
    const double norm = checkPlane(file.source(), normal, offsetMm);
    if (std::abs(norm - 1.0) > kUnitNormalTolerance) {
      rig.laserPlane = geometry::Plane{normal / norm, offsetMm / norm};
    } else {
      rig.laserPlane = geometry::Plane{normal, offsetMm};
    }
  }
  if (file.has("nominal_diameter_mm")) {
    rig.nominalDiameterMm =
        file.real("nominal_diameter_mm", "the pipe's nominal inside diameter, mm");
  }
  validateRig(rig, file.source());
  return rig;
}

void saveRig(const geometry::Rig& rig, const std::filesystem::path& path) {
  validateRig(rig, path.string() + " (not saved)");
  std::string text;
  try {
    cv::FileStorage storage(
        ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    storage << "ir_width" << rig.left.widthPx << "ir_height" << rig.left.heightPx;
    storage << "rgb_width" << rig.rgb.widthPx << "rgb_height" << rig.rgb.heightPx;
    storage << "M1" << toMat(rig.left.intrinsicMatrix()) << "D1"
            << distortionMat(rig.left.distortion);
    storage << "M2" << toMat(rig.right.intrinsicMatrix()) << "D2"
            << distortionMat(rig.right.distortion);
    storage << "R" << toMat(rig.rightFromLeft.rotation) << "T"
            << toMat(rig.rightFromLeft.translation);
    storage << "M3" << toMat(rig.rgb.intrinsicMatrix()) << "D3"
            << distortionMat(rig.rgb.distortion);
    storage << "R3" << toMat(rig.rgbFromLeft.rotation) << "T3"
            << toMat(rig.rgbFromLeft.translation);
    storage << "encoder_counts_per_rev" << rig.encoderCountsPerRev;
    storage << "wheel_circumference_mm" << rig.wheelCircumferenceMm;
    if (rig.laserPlane) {
      // FORMAT.md promises a unit normal; Plane's contract already demands one.
      Eigen::Vector3d normal = rig.laserPlane->normal;
      double offsetMm = rig.laserPlane->offset;
      const double norm = normal.stableNorm();
      if (std::abs(norm - 1.0) > kUnitNormalTolerance) {
        normal /= norm;
        offsetMm /= norm;
      }
      storage << "laser_plane"
              << (cv::Mat_<double>(1, 4) << normal.x(), normal.y(), normal.z(), offsetMm);
    }
    if (rig.nominalDiameterMm) storage << "nominal_diameter_mm" << *rig.nominalDiameterMm;
    text = storage.releaseAndGetString();
  } catch (const cv::Exception& exception) {
    throw std::runtime_error(path.string() + ": cannot format the rig (" + exception.err + ")");
  }

  // Written beside the target and renamed over it, so a crash never leaves half a rig.yaml.
  std::filesystem::path partial = path;
  partial += ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error(path.string() + ": cannot be written (" + systemError(errno) + ")");
    }
    out << text;
    out.flush();
    if (!out) {
      const int errorNumber = errno;
      out.close();
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw std::runtime_error(path.string() + ": cannot be written (" + systemError(errorNumber) +
                               ")");
    }
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw std::runtime_error(path.string() + ": cannot be written (" + error.message() + ")");
  }
}

}  // namespace pipescan::io
