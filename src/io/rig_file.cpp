#include "pipescan/io/rig_file.h"

#include <cerrno>
#include <cmath>
#include <fstream>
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
  out << value;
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

void checkImageSize(const std::string& source, const char* key, int valuePx) {
  if (valuePx <= 0) {
    fail(source, key,
         "must be a positive integer (image size, px), got " + std::to_string(valuePx));
  }
}

void checkFinite(const std::string& source, const char* key, const char* what, double value) {
  if (!std::isfinite(value)) {
    fail(source, key,
         std::string("holds a non-finite ") + what + " (" + formatNumber(value) +
             "); every value must be a finite number");
  }
}

void checkCamera(const std::string& source, const geometry::CameraModel& camera,
                 const char* matrixKey, const char* distortionKey) {
  checkFinite(source, matrixKey, "fx", camera.fx);
  checkFinite(source, matrixKey, "fy", camera.fy);
  checkFinite(source, matrixKey, "cx", camera.cx);
  checkFinite(source, matrixKey, "cy", camera.cy);
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    fail(source, matrixKey,
         "must have positive focal lengths fx, fy (px), got fx " + formatNumber(camera.fx) +
             ", fy " + formatNumber(camera.fy));
  }
  // A principal point off the image means swapped sizes, wrong units or a failed calibration.
  if (!(camera.cx >= 0.0 && camera.cx < camera.widthPx && camera.cy >= 0.0 &&
        camera.cy < camera.heightPx)) {
    fail(source, matrixKey,
         "has its principal point (cx " + formatNumber(camera.cx) + ", cy " +
             formatNumber(camera.cy) + ") outside the " + std::to_string(camera.widthPx) + "x" +
             std::to_string(camera.heightPx) +
             " image; expected 0 <= cx < width, 0 <= cy < height");
  }
  const geometry::Distortion& d = camera.distortion;
  checkFinite(source, distortionKey, "k1", d.k1);
  checkFinite(source, distortionKey, "k2", d.k2);
  checkFinite(source, distortionKey, "p1", d.p1);
  checkFinite(source, distortionKey, "p2", d.p2);
  checkFinite(source, distortionKey, "k3", d.k3);
}

void checkPose(const std::string& source, const geometry::RigidTransform& pose,
               const char* rotationKey, const char* translationKey, bool isStereoBaseline) {
  const Eigen::Matrix3d& r = pose.rotation;
  if (!r.allFinite()) {
    fail(source, rotationKey, "holds a non-finite value; every value must be a finite number");
  }
  if (!geometry::isRotation(r, kRotationTolerance)) {
    const double orthogonality =
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    fail(source, rotationKey,
         "must be a rotation matrix (R^T R = I and det R = +1 within " +
             formatNumber(kRotationTolerance) + "), got max |R^T R - I| = " +
             formatNumber(orthogonality) + ", det R = " + formatNumber(r.determinant()));
  }
  const Eigen::Vector3d& t = pose.translation;
  if (!t.allFinite()) {
    fail(source, translationKey,
         "holds a non-finite value " + formatVector(t) + "; every value must be a finite number");
  }
  if (isStereoBaseline && !(t.norm() > 0.0)) {
    fail(source, translationKey,
         "must be a non-zero translation (mm): it is the stereo baseline, got " + formatVector(t));
  }
}

// Throws unless (normal, offset) describes a plane; returns |normal|.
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
  return norm;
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
  checkPose(source, rig.rightFromLeft, "R", "T", true);
  checkPose(source, rig.rgbFromLeft, "R3", "T3", false);
  if (rig.encoderCountsPerRev <= 0) {
    fail(source, "encoder_counts_per_rev",
         "must be a positive integer (counts per wheel revolution), got " +
             std::to_string(rig.encoderCountsPerRev));
  }
  if (!std::isfinite(rig.wheelCircumferenceMm) || !(rig.wheelCircumferenceMm > 0.0)) {
    fail(source, "wheel_circumference_mm",
         "must be a positive finite number (mm), got " + formatNumber(rig.wheelCircumferenceMm));
  }
  if (rig.laserPlane) checkPlane(source, rig.laserPlane->normal, rig.laserPlane->offset);
  if (rig.nominalDiameterMm &&
      (!std::isfinite(*rig.nominalDiameterMm) || !(*rig.nominalDiameterMm > 0.0))) {
    fail(source, "nominal_diameter_mm",
         "must be a positive finite number (mm), got " + formatNumber(*rig.nominalDiameterMm));
  }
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
