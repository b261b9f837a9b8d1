#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::wire::test {

/// Options of a synthetic ring: which slots are valid, whether points carry colour.
struct SyntheticRingOptions {
  int rayCount = 3000;
  double invalidShare = 0.1;  ///< Share of slots left invalid (chosen at random).
  bool colour = true;         ///< Valid points get hasColour (at random, 80 %) and RGB.
  std::uint32_t seed = 1;
};

/// A ring with random values in every field, within docs/wire.md "Limits" (all three methods,
/// signed zeros and denormals among the floats to show bit-exactness), deterministic for a
/// seed. Invalid slots are RingPoint{}.
profile::RingScan syntheticRing(const SyntheticRingOptions& options);

/// Empty when `a` and `b` are bit-identical in every field that the wire carries (all fields of
/// valid points; invalid points must equal RingPoint{}), else the first difference in words.
std::string ringDifference(const profile::RingScan& a, const profile::RingScan& b);

/// Appends a protobuf varint.
void appendVarint(std::string& bytes, std::uint64_t value);
/// Appends a length-delimited field (wire type 2) with number `field` holding `content`.
void appendLengthDelimited(std::string& bytes, std::uint32_t field, std::string_view content);
/// Appends a varint field (wire type 0).
void appendVarintField(std::string& bytes, std::uint32_t field, std::uint64_t value);

}  // namespace pipescan::wire::test
