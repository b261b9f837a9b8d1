#pragma once

// Debris on the invert: stones and lumps of deposit that hide the wall and the ring behind
// them and on which the sheet draws its own curve.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "camera_rays.h"
#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// invert.debris_count spheres drawn from the seed (clock 180 +- debris_spread_deg, axial
/// uniform in the range, radius uniform), each resting on the wall at its clock with its centre
/// (1 - debris_sunk_fraction) x its radius inside the wall, none overlapping another (rejection,
/// at most 200 draws per stone). Immutable after construction; thread-safe.
class Debris {
 public:
  Debris(const InvertParams& invert, const PipeModel& pipe, std::uint64_t seed);

  bool active() const { return !stones_.empty(); }
  const std::vector<DebrisStone>& stones() const { return stones_; }

  /// The nearest stone that origin + t dir (unit dir) enters with tMin < t < tMax: its index,
  /// and t; -1 when none does. Among `candidates` when given, else among every stone.
  int intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin, double tMax,
                double& t, const std::uint16_t* candidates = nullptr, std::size_t count = 0) const;

  /// Per camera and exposure: which stones each of the camera's tiles may see. Plain data.
  struct TileLists {
    std::vector<std::uint32_t> start;  // per tile, CSR offsets into `stones`
    std::vector<std::uint16_t> stones;
    struct Cone {
      Eigen::Vector3f axis;
      float cosRadius;
      float sinRadius;
      std::uint16_t stone;
    };
    std::vector<Cone> cones;  // scratch: each stone as seen from the camera
    bool any = false;
  };
  /// Fills `lists` for the camera of `rays` centred at `originPipe`, rig-to-pipe rotation
  /// `rotation`. Allocates only as the lists grow.
  void cull(const CameraRays& rays, const Eigen::Vector3d& originPipe,
            const Eigen::Matrix3d& rotation, TileLists& lists) const;

 private:
  std::vector<DebrisStone> stones_;
};

}  // namespace pipescan::sim::detail
