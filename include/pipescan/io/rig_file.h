#pragma once

#include <filesystem>
#include <string>

#include "pipescan/geometry/rig.h"

namespace pipescan::io {

/// Reads a rig.yaml (FORMAT.md, OpenCV FileStorage). Throws InputError "FILE: key 'KEY' ..."
/// naming the file, the key, the valid range and the value when a key is missing, has the wrong
/// shape or type, holds a non-finite number, or describes a rig that cannot physically exist:
/// - image sizes 16..16384 px;
/// - focal lengths fx 0.1..20 times the image width (a pinhole field of view of 157..2.9 deg)
///   and fy 0.5..2 times fx; the principal point inside the image;
/// - distortion (k1 k2 p1 p2 k3) that every pixel can be undistorted with: the radial model
///   r (1 + k1 r^2 + k2 r^4 + k3 r^6) increasing from the centre to the image corner (so each
///   pixel has one ray), scaling the corner's radius by 0.25..4 (real lenses: ~0.6..1.1), and
///   tangential terms moving the corner by at most 10 % of its radius (3 |p| r);
/// - R a rotation (orthonormal, det +1) of at most 30 deg, and the right camera's centre -R^T T
///   5..1000 mm from the left one and within 30 deg of its +x axis (a horizontal pair, as
///   geometry::StereoRectification needs);
/// - R3 a rotation of less than 90 deg (the colour camera looks forward), |T3| <= 1000 mm;
/// - encoder counts positive, the wheel circumference 0..10000 mm, the nominal diameter
///   10..10000 mm;
/// - the laser plane's normal non-zero and tilted at most 45 deg from the optical axis, the
///   plane crossing that axis 10..10000 mm in front of the left camera.
/// Each bound lies well beyond any working rig, so that it catches a wrong file, unit or frame,
/// never a slightly poor calibration (src/io/rig_file.cpp gives the reason of each).
///
/// Accepted beyond FORMAT.md's letter, because the meaning is unambiguous: vectors in either
/// orientation (T, T3 as 3x1 or 1x3; D1, D2, D3 as 1x5 or 5x1; laser_plane as 1x4 or 4x1), an
/// integer literal for a double key (`wheel_circumference_mm: 220`), a laser plane whose normal is
/// not unit length (it is normalised, d scaled with it), and keys FORMAT.md does not name
/// (ignored). Refused beyond the list above: a key given twice, a matrix that is not CV_64F (dt
/// `d`), an intrinsic matrix with non-zero skew or a bottom row other than (0 0 1), and a
/// directory or a file that is not FileStorage YAML.
geometry::Rig loadRig(const std::filesystem::path& path);

/// Writes `rig` as rig.yaml per FORMAT.md; optional keys are written only when set. Doubles are
/// written with 17 significant digits, so loadRig(saveRig(rig)) reproduces every value exactly.
/// The file is written beside its final name and renamed into place, so an existing rig.yaml is
/// either kept or fully replaced. Throws InputError (from validateRig) when `rig` would not pass
/// loadRig's checks, and std::runtime_error naming the file when it cannot be written.
void saveRig(const geometry::Rig& rig, const std::filesystem::path& path);

/// The checks loadRig applies to the values of a rig, for rigs built in code (calibration, the
/// simulator) before they are saved or used. Throws InputError "<source>: key '<rig.yaml key>'
/// ..." naming the first offending value and what would be valid. Thread-safe.
void validateRig(const geometry::Rig& rig, const std::string& source);

}  // namespace pipescan::io
