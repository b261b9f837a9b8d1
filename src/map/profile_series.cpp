#include "pipescan/map/profile_series.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::map {

namespace {

std::int64_t floorHalf(std::int64_t value) {
  return value >= 0 ? value / 2 : -((-value + 1) / 2);
}

}  // namespace

void ProfileSeries::Accumulator::merge(const Accumulator& other) {
  if (other.rings == 0) return;
  if (rings == 0) {
    *this = other;
    return;
  }
  rings += other.rings;
  diameterSum += other.diameterSum;
  minDiameter = std::min(minDiameter, other.minDiameter);
  maxDiameter = std::max(maxDiameter, other.maxDiameter);
  ovalitySum += other.ovalitySum;
  maxOvality = std::max(maxOvality, other.maxOvality);
}

ProfileSeries::ProfileSeries(double binMm, int maxBins) : binMm_(binMm), maxBins_(maxBins) {
  if (!(binMm > 0.0) || !std::isfinite(binMm)) {
    throw InputError("profile series bin length " + std::to_string(binMm) + " mm: must be > 0");
  }
  if (maxBins < 16) {
    throw InputError("profile series: " + std::to_string(maxBins) + " bins; need at least 16");
  }
  bins_.resize(static_cast<std::size_t>(maxBins));
}

void ProfileSeries::coarsen() {
  const std::int64_t newFirst = floorHalf(firstIndex_);
  for (std::int64_t p = 0; p < maxBins_; ++p) {
    const Accumulator source = bins_[static_cast<std::size_t>(p)];
    bins_[static_cast<std::size_t>(p)] = Accumulator{};
    const std::int64_t q = floorHalf(firstIndex_ + p) - newFirst;  // q <= p
    bins_[static_cast<std::size_t>(q)].merge(source);
  }
  firstIndex_ = newFirst;
  usedLo_ = floorHalf(usedLo_);
  usedHi_ = floorHalf(usedHi_);
  binMm_ *= 2.0;
}

void ProfileSeries::addRing(const profile::RingScan& ring) {
  if (!ring.valid || !std::isfinite(ring.distanceMm) || !std::isfinite(ring.diameterMm)) return;
  auto indexOf = [&] { return static_cast<std::int64_t>(std::floor(ring.distanceMm / binMm_)); };
  std::int64_t index = indexOf();
  if (!started_) {
    started_ = true;
    firstIndex_ = index - maxBins_ / 8;  // room behind the start for the robot backing up
    usedLo_ = usedHi_ = index;
  }
  while (std::max(usedHi_, index) - std::min(usedLo_, index) + 1 > maxBins_) {
    coarsen();
    index = indexOf();
  }
  // Slide the stored range so that it covers both the used bins and this one.
  std::int64_t shift = 0;
  if (index < firstIndex_) shift = index - firstIndex_;
  if (index >= firstIndex_ + maxBins_) shift = index - (firstIndex_ + maxBins_ - 1);
  if (shift != 0) {
    const std::int64_t newFirst = firstIndex_ + shift;
    if (shift > 0) {
      for (std::int64_t p = 0; p < maxBins_; ++p) {
        const std::int64_t from = p + shift;
        bins_[static_cast<std::size_t>(p)] =
            from < maxBins_ ? bins_[static_cast<std::size_t>(from)] : Accumulator{};
      }
    } else {
      for (std::int64_t p = maxBins_ - 1; p >= 0; --p) {
        const std::int64_t from = p + shift;
        bins_[static_cast<std::size_t>(p)] =
            from >= 0 ? bins_[static_cast<std::size_t>(from)] : Accumulator{};
      }
    }
    firstIndex_ = newFirst;
  }
  usedLo_ = std::min(usedLo_, index);
  usedHi_ = std::max(usedHi_, index);
  Accumulator ringFigures;
  ringFigures.rings = 1;
  ringFigures.diameterSum = ring.diameterMm;
  ringFigures.minDiameter = ring.minDiameterMm;
  ringFigures.maxDiameter = ring.maxDiameterMm;
  ringFigures.ovalitySum = ring.ovalityPct;
  ringFigures.maxOvality = ring.ovalityPct;
  bins_[static_cast<std::size_t>(index - firstIndex_)].merge(ringFigures);
}

std::vector<ProfileBin> ProfileSeries::bins() const {
  std::vector<ProfileBin> result;
  for (std::int64_t p = 0; p < maxBins_; ++p) {
    const Accumulator& a = bins_[static_cast<std::size_t>(p)];
    if (a.rings == 0) continue;
    ProfileBin bin;
    bin.startMm = static_cast<double>(firstIndex_ + p) * binMm_;
    bin.lengthMm = binMm_;
    bin.rings = a.rings;
    bin.meanDiameterMm = a.diameterSum / static_cast<double>(a.rings);
    bin.minDiameterMm = a.minDiameter;
    bin.maxDiameterMm = a.maxDiameter;
    bin.meanOvalityPct = a.ovalitySum / static_cast<double>(a.rings);
    bin.maxOvalityPct = a.maxOvality;
    result.push_back(bin);
  }
  return result;
}

}  // namespace pipescan::map
