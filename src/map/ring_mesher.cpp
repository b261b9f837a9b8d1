#include "pipescan/map/ring_mesher.h"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "pipescan/common/input_error.h"
#include "pipescan/map/cross_section_frame.h"

namespace pipescan::map {

RingMesher::RingMesher(const MeshOptions& options) : options_(options) {
  if (!(options.ringStepMm >= 0.0) || !std::isfinite(options.ringStepMm)) {
    throw InputError("mesh option ring_step_mm = " + std::to_string(options.ringStepMm) +
                     ": must be a finite number >= 0");
  }
  if (options.pointStride < 1) {
    throw InputError("mesh option point_stride = " + std::to_string(options.pointStride) +
                     ": must be >= 1");
  }
  if (!(options.maxRingGapMm > 0.0)) {
    throw InputError("mesh option max_ring_gap_mm = " + std::to_string(options.maxRingGapMm) +
                     ": must be > 0");
  }
}

bool RingMesher::addRing(const profile::RingScan& ring) {
  if (!ring.valid || ring.points.empty()) {
    brokenSinceMeshed_ = true;
    return false;
  }
  if (havePrevious_ && std::abs(ring.distanceMm - previousDistanceMm_) < options_.ringStepMm) {
    return false;
  }
  const std::size_t slots = ring.points.size();
  const std::size_t stride = static_cast<std::size_t>(options_.pointStride);
  const std::size_t samples = (slots + stride - 1) / stride;
  if (vertexCount_ + static_cast<std::int64_t>(samples) >
      std::numeric_limits<std::int32_t>::max()) {
    ++ringsRefused_;
    brokenSinceMeshed_ = true;
    return false;
  }
  const bool joinable = havePrevious_ && !brokenSinceMeshed_ && previousIndex_.size() == samples &&
                        std::abs(ring.distanceMm - previousDistanceMm_) <= options_.maxRingGapMm;

  if (currentIndex_.size() != samples) {
    currentIndex_.assign(samples, -1);
    currentPosition_.assign(samples, Eigen::Vector3f::Zero());
  }
  if (vertices_.capacity() < samples) vertices_.reserve(samples);
  if (faces_.capacity() < 2 * samples) faces_.reserve(2 * samples);
  vertices_.clear();
  faces_.clear();

  const CrossSectionFrame frame(ring.centerMm, ring.axis);
  const float distanceMm = static_cast<float>(ring.distanceMm);
  for (std::size_t sample = 0; sample < samples; ++sample) {
    const profile::RingPoint& point = ring.points[sample * stride];
    currentIndex_[sample] = -1;
    if (!point.valid || !point.positionMm.allFinite() || !std::isfinite(point.deviationMm)) {
      continue;
    }
    Eigen::Vector3f position = frame.toSection(point.positionMm);
    position.z() += distanceMm;
    MeshVertex vertex;
    vertex.positionMm = position;
    if (point.hasColour) {
      vertex.red = point.red;
      vertex.green = point.green;
      vertex.blue = point.blue;
    } else {
      vertex.red = vertex.green = vertex.blue = kNoColourGrey;
    }
    vertex.deviationMm = point.deviationMm;
    currentIndex_[sample] =
        static_cast<std::int32_t>(vertexCount_ + static_cast<std::int64_t>(vertices_.size()));
    currentPosition_[sample] = position;
    vertices_.push_back(vertex);
  }

  if (joinable) {
    for (std::size_t i = 0; i < samples; ++i) {
      const std::size_t next = (i + 1) % samples;
      if (next == i) break;  // a single-sample ring has no neighbouring slots
      const std::int32_t a = previousIndex_[i];
      const std::int32_t b = previousIndex_[next];
      const std::int32_t c = currentIndex_[next];
      const std::int32_t d = currentIndex_[i];
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;  // a gap: left open, not bridged
      const Eigen::Vector3f& pa = previousPosition_[i];
      const Eigen::Vector3f normal =
          (previousPosition_[next] - pa).cross(currentPosition_[next] - pa);
      // Outwards: away from the axis, i.e. along the quad's radial (x, y) direction.
      const Eigen::Vector3f centroid =
          0.25f * (pa + previousPosition_[next] + currentPosition_[next] + currentPosition_[i]);
      const bool outward = normal.x() * centroid.x() + normal.y() * centroid.y() >= 0.0f;
      if (outward) {
        faces_.push_back({{a, b, c}});
        faces_.push_back({{a, c, d}});
      } else {
        faces_.push_back({{a, c, b}});
        faces_.push_back({{a, d, c}});
      }
    }
  }

  previousIndex_.swap(currentIndex_);
  previousPosition_.swap(currentPosition_);
  if (currentIndex_.size() != samples) {
    currentIndex_.assign(samples, -1);
    currentPosition_.assign(samples, Eigen::Vector3f::Zero());
  }
  havePrevious_ = true;
  brokenSinceMeshed_ = false;
  previousDistanceMm_ = ring.distanceMm;
  vertexCount_ += static_cast<std::int64_t>(vertices_.size());
  faceCount_ += static_cast<std::int64_t>(faces_.size());
  return true;
}

}  // namespace pipescan::map
