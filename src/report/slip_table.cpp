#include "pipescan/report/slip_table.h"

namespace pipescan::report {

namespace {

void appendNumber(std::string& out, NumberWarnings& warnings, const char* column, double value,
                  int decimals) {
  if (appendFiniteNumber(out, value, decimals)) return;
  warnings.report(std::string("slip.csv ") + column, value, "an empty field");
}

}  // namespace

std::string slipCsv(const std::vector<profile::WheelSlip>& stretches, NumberWarnings& warnings) {
  std::string out(kSlipCsvHeader);
  out += '\n';
  for (const profile::WheelSlip& slip : stretches) {
    appendNumber(out, warnings, "from_distance_mm", slip.fromDistanceMm, 1);
    out += ',';
    appendNumber(out, warnings, "to_distance_mm", slip.toDistanceMm, 1);
    out += ',';
    out += std::to_string(slip.fromTimestampNs);
    out += ',';
    out += std::to_string(slip.toTimestampNs);
    out += ',';
    appendNumber(out, warnings, "encoder_travel_mm", slip.encoderTravelMm, 1);
    out += ',';
    appendNumber(out, warnings, "visual_travel_mm", slip.visualTravelMm, 1);
    out += ',';
    appendNumber(out, warnings, "slip_pct", slip.slipPct(), 2);
    out += slip.open ? ",1\n" : ",0\n";
  }
  return out;
}

}  // namespace pipescan::report
