#pragma once

#include <cstdint>
#include <vector>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::map {

/// Diameter and ovality over one stretch of the pipe, from the valid rings in it.
struct ProfileBin {
  double startMm = 0.0;   ///< Distance of the stretch's start, mm.
  double lengthMm = 0.0;  ///< Its length, mm.
  std::int64_t rings = 0;
  double meanDiameterMm = 0.0;  ///< Mean of the rings' fitted diameters.
  double minDiameterMm = 0.0;   ///< Smallest min diameter through the centre.
  double maxDiameterMm = 0.0;   ///< Largest max diameter through the centre.
  double meanOvalityPct = 0.0;
  double maxOvalityPct = 0.0;
};

/// Diameter and ovality along the pipe for profile.png, in bounded memory: rings are summed
/// into bins of binMm along the pipe; when the run outgrows maxBins bins, neighbouring bins are
/// merged in pairs (the bin length doubles). Copyable. Bound to one thread.
class ProfileSeries {
 public:
  /// Initial bin length (mm, > 0) and the most bins kept (>= 16).
  explicit ProfileSeries(double binMm = 1.0, int maxBins = 4096);

  /// Adds a ring's figures at its distance; invalid rings are ignored. No allocation.
  void addRing(const profile::RingScan& ring);

  /// The bins holding rings, in order of distance.
  std::vector<ProfileBin> bins() const;
  double binMm() const { return binMm_; }  ///< Current stretch length, mm.
  /// Heap bytes held.
  std::size_t memoryBytes() const { return bins_.capacity() * sizeof(Accumulator); }

 private:
  struct Accumulator {
    std::int64_t rings = 0;
    double diameterSum = 0.0;
    double minDiameter = 0.0;
    double maxDiameter = 0.0;
    double ovalitySum = 0.0;
    double maxOvality = 0.0;
    void merge(const Accumulator& other);
  };
  void coarsen();

  double binMm_;
  std::int64_t maxBins_;
  std::vector<Accumulator> bins_;
  bool started_ = false;
  std::int64_t firstIndex_ = 0;  // absolute bin index of bins_[0]
  std::int64_t usedLo_ = 0;
  std::int64_t usedHi_ = 0;
};

}  // namespace pipescan::map
