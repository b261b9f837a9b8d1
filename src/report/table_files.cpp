#include "pipescan/report/table_files.h"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace pipescan::report {

namespace {

void appendInteger(std::string& out, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

// Fixed-point with `decimals` digits, locale-independent; non-finite values stay empty.
void appendFixed(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) return;
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  if (result.ec != std::errc()) return;
  // "-0.000" reads as a sign that is not there.
  std::string_view text(buffer, static_cast<std::size_t>(result.ptr - buffer));
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string_view::npos) {
    text.remove_prefix(1);
  }
  out.append(text);
}

}  // namespace

void appendProfileCsvRow(std::string& out, const profile::RingScan& ring) {
  appendInteger(out, ring.frameIndex);
  out += ',';
  appendInteger(out, ring.timestampNs);
  out += ',';
  appendFixed(out, ring.distanceMm, 3);
  out += ',';
  if (ring.valid) {
    appendFixed(out, ring.centerMm.x(), 3);
    out += ',';
    appendFixed(out, ring.centerMm.y(), 3);
    out += ',';
    appendFixed(out, ring.diameterMm, 3);
    out += ',';
    appendFixed(out, ring.minDiameterMm, 3);
    out += ',';
    appendFixed(out, ring.maxDiameterMm, 3);
    out += ',';
    appendFixed(out, ring.ovalityPct, 3);
    out += ',';
  } else {
    out += ",,,,,,";
  }
  appendFixed(out, ring.coveragePct, 2);
  out += ring.valid ? ",1\n" : ",0\n";
}

std::string defectsCsv(const std::vector<map::Defect>& defects) {
  std::string out(kDefectsCsvHeader);
  out += '\n';
  for (const map::Defect& defect : defects) {
    appendInteger(out, defect.id);
    out += ',';
    out += map::defectKindName(defect.kind);
    out += ',';
    appendFixed(out, defect.startMm, 2);
    out += ',';
    appendFixed(out, defect.endMm, 2);
    out += ',';
    appendFixed(out, defect.clockFromDeg, 2);
    out += ',';
    appendFixed(out, defect.clockToDeg, 2);
    out += ',';
    appendFixed(out, defect.peakMm, 2);
    out += ',';
    appendFixed(out, defect.areaMm2, 1);
    out += '\n';
  }
  return out;
}

}  // namespace pipescan::report
