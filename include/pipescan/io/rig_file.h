#pragma once

#include <filesystem>
#include <string>

#include "pipescan/geometry/rig.h"

namespace pipescan::io {

/// Reads a rig.yaml (FORMAT.md, OpenCV FileStorage). Throws InputError naming the file and the
/// key when a key is missing, has the wrong shape or type, holds a non-finite number, when R or
/// R3 is not a rotation, when sizes/focal lengths/encoder values are not positive, or when the
/// laser plane's normal is zero.
///
/// Accepted beyond FORMAT.md's letter, because the meaning is unambiguous: vectors in either
/// orientation (T, T3 as 3x1 or 1x3; D1, D2, D3 as 1x5 or 5x1; laser_plane as 1x4 or 4x1), an
/// integer literal for a double key (`wheel_circumference_mm: 220`), a laser plane whose normal is
/// not unit length (it is normalised, d scaled with it), and keys FORMAT.md does not name
/// (ignored). Refused beyond the list above: a key given twice, a matrix that is not CV_64F (dt
/// `d`), an intrinsic matrix with non-zero skew or a bottom row other than (0 0 1), a principal
/// point outside its image, and a zero stereo baseline T.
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
