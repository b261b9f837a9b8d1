#include "pipescan/report/table_files.h"

#include <charconv>
#include <cstdint>

namespace pipescan::report {

namespace {

void appendInteger(std::string& out, std::int64_t value) {
  char buffer[24];  // 19 digits and a sign: any int64
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

// One CSV file's numeric fields: through the one formatter; a value that cannot be written
// leaves its field empty (FORMAT.md's "unknown") and is named once.
class CsvNumbers {
 public:
  CsvNumbers(std::string& out, NumberWarnings& warnings, const char* file)
      : out_(out), warnings_(warnings), file_(file) {}
  void append(const char* column, double value, int decimals) {
    if (appendFiniteNumber(out_, value, decimals)) return;
    warnings_.report(std::string(file_) + ' ' + column, value, "an empty field");
  }

 private:
  std::string& out_;
  NumberWarnings& warnings_;
  const char* file_;
};

}  // namespace

void appendProfileCsvRow(std::string& out, const profile::RingScan& ring,
                         NumberWarnings& warnings) {
  CsvNumbers numbers(out, warnings, "profiles.csv");
  appendInteger(out, ring.frameIndex);
  out += ',';
  appendInteger(out, ring.timestampNs);
  out += ',';
  numbers.append("distance_mm", ring.distanceMm, 3);
  out += ',';
  if (ring.valid) {
    numbers.append("center_x_mm", ring.centerMm.x(), 3);
    out += ',';
    numbers.append("center_y_mm", ring.centerMm.y(), 3);
    out += ',';
    numbers.append("diameter_mm", ring.diameterMm, 3);
    out += ',';
    numbers.append("min_diameter_mm", ring.minDiameterMm, 3);
    out += ',';
    numbers.append("max_diameter_mm", ring.maxDiameterMm, 3);
    out += ',';
    numbers.append("ovality_pct", ring.ovalityPct, 3);
    out += ',';
  } else {
    out += ",,,,,,";
  }
  numbers.append("coverage_pct", ring.coveragePct, 2);
  out += ring.valid ? ",1," : ",0,";
  // Additions (docs/outputs.md): the encoder's own distance and the wheel-slip flag.
  numbers.append("encoder_distance_mm", ring.encoderDistanceMm, 3);
  out += ring.slipping ? ",1" : ",0";
  // The missing-wall reasons' shares of the ring's slots, in WallReason order (the header's).
  for (std::size_t k = 0; k < profile::kWallReasonCount; ++k) {
    out += ',';
    numbers.append("wall share", static_cast<double>(ring.wallSharePct[k]), 2);
  }
  out += '\n';
}

void appendProfileCsvRow(std::string& out, const profile::RingScan& ring) {
  NumberWarnings warnings;
  appendProfileCsvRow(out, ring, warnings);
}

std::string defectsCsv(const std::vector<map::Defect>& defects, NumberWarnings& warnings) {
  std::string out(kDefectsCsvHeader);
  out += '\n';
  CsvNumbers numbers(out, warnings, "defects.csv");
  for (const map::Defect& defect : defects) {
    appendInteger(out, defect.id);
    out += ',';
    out += map::defectKindName(defect.kind);
    out += ',';
    numbers.append("start_mm", defect.startMm, 2);
    out += ',';
    numbers.append("end_mm", defect.endMm, 2);
    out += ',';
    numbers.append("clock_from_deg", defect.clockFromDeg, 2);
    out += ',';
    numbers.append("clock_to_deg", defect.clockToDeg, 2);
    out += ',';
    numbers.append("peak_mm", defect.peakMm, 2);
    out += ',';
    numbers.append("area_mm2", defect.areaMm2, 1);
    out += '\n';
  }
  return out;
}

std::string defectsCsv(const std::vector<map::Defect>& defects) {
  NumberWarnings warnings;
  return defectsCsv(defects, warnings);
}

}  // namespace pipescan::report
