#pragma once

// What the simulated cameras look at: the pipe's wall as the two ray casters see it, and its
// texture. Shared by the sensor models; the Simulator owns the parts.

#include "bulk_wall_caster.h"
#include "wall_ray_caster.h"
#include "wall_texture.h"

namespace pipescan::sim::detail {

/// References to the scene's immutable parts (thread-safe to share). Plain aggregate.
struct WallScene {
  const WallRayCaster& caster;  ///< exact hits (defects, water), double
  const BulkWallCaster& bulk;   ///< whole rows against the reference wall, float
  const WallTexture& texture;
};

}  // namespace pipescan::sim::detail
