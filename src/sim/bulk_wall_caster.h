#pragma once

// The fast first pass of the renderer: whole image rows against the reference (defect-free)
// wall and the water, in float, and a conservative screen for the rays that may meet a defect
// (those go on to WallRayCaster).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "camera_rays.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/pipe_model.h"

namespace pipescan::sim::detail {

/// Surface codes of BulkRow::surface and the renderers' per-pixel surface buffers.
constexpr std::uint8_t kWall = 1;
constexpr std::uint8_t kWater = 2;
constexpr std::uint8_t kDebris = 3;  // set by the renderers' debris pass, never by the bulk pass

/// Per-frame constants of one camera for the bulk pass: rows mapping rig-frame ray directions to
/// ellipse-scaled pipe coordinates (u / a, w / b), pipe z and pipe y.
struct BulkGeometry {
  float rowU[3], rowW[3], rowZ[3], rowY[3];
  float ou, ow, oz, oy, qc;
  float a, b, sinPhi, cosPhi;
};

/// Bulk intersections of one image row: distance along the ray (mm), pipe z, clock in turns
/// [0, 1), cosine of incidence and surface (kWall or kWater; 32-bit: same lanes as the floats).
struct BulkRow {
  std::vector<float> t, z, turns, cosIncidence;
  std::vector<std::uint32_t> surface;
  void resize(std::size_t n) {
    t.resize(n);
    z.resize(n);
    turns.resize(n);
    cosIncidence.resize(n);
    surface.resize(n);
  }
};

/// Conservative test of one camera in one frame: may the ray whose reference-wall hit is at
/// (z, turns) meet a defect within its bracket? Along the bracket the ray travels at most
/// bracket / cos(incidence), its z changes by no more than that, and its clock by at most
/// |origin_xy| / rho^2 per mm (the ray's component across the radial direction of its point is
/// |d_xy x o_xy| / rho); `clockPerMm` is that bound. Plain data plus the pipe it asks.
struct DefectScreen {
  const PipeModel* pipe = nullptr;
  bool defects = false;  // false: no pixel needs the exact pass
  float fromMm = 0.0f;   // pipe z range of the height field
  float toMm = 0.0f;
  float bracketMm = 0.0f;
  double clockPerMm = 0.0;

  bool mayMeetDefect(float z, float turns, float cosIncidence) const {
    if (!defects) return false;
    const float reach = bracketMm / std::max(cosIncidence, 0.02f);
    if (z + reach < fromMm || z - reach > toMm) return false;
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    const double clock = kTwoPi * static_cast<double>(turns);
    const double clockReach = static_cast<double>(reach) * clockPerMm + 2e-3;
    return pipe->mayHaveDefects(static_cast<double>(z - reach), static_cast<double>(z + reach),
                                clock - clockReach, clock + clockReach);
  }
};

/// Closed-form ray / elliptic-cylinder and water-plane intersections of whole rows, in float and
/// branch-free so that the compiler vectorises them. Keeps a reference to `pipe`, which must
/// outlive it. Immutable; thread-safe.
class BulkWallCaster {
 public:
  explicit BulkWallCaster(const PipeModel& pipe);

  /// The per-frame constants of a camera centred at `centreInRig`, the rig at `pipeFromRig`.
  BulkGeometry geometry(const Eigen::Vector3d& centreInRig,
                        const geometry::RigidTransform& pipeFromRig) const;

  /// The defect screen of a camera centred at `originPipe` (pipe frame).
  DefectScreen defectScreen(const Eigen::Vector3d& originPipe) const;

  /// Intersects rays [first, first + count) of `rays` into row[0, count).
  void intersectRow(const BulkGeometry& g, const CameraRays& rays, std::size_t first, int count,
                    BulkRow& row) const;

 private:
  const PipeModel& pipe_;
  double sinPhi_;
  double cosPhi_;
  std::optional<double> waterY_;
};

}  // namespace pipescan::sim::detail
