#include "pipescan/report/run_summary.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace pipescan::report {

namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char character : text) {
    const auto code = static_cast<unsigned char>(character);
    switch (character) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (code < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x", code);
          out += escaped;
        } else {
          out += character;  // UTF-8 passes through unchanged
        }
    }
  }
  out += '"';
  return out;
}

std::string number(double value, int decimals) {
  if (!std::isfinite(value)) return "null";
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  std::string text(buffer, result.ptr);
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string number(const std::optional<double>& value, int decimals) {
  return value ? number(*value, decimals) : "null";
}

class ObjectWriter {
 public:
  explicit ObjectWriter(std::string& out, int indent) : out_(out), indent_(indent) { out_ += "{"; }
  void field(const char* key, const std::string& jsonValue) {
    out_ += first_ ? "\n" : ",\n";
    first_ = false;
    out_.append(static_cast<std::size_t>(indent_ + 2), ' ');
    out_ += '"';
    out_ += key;
    out_ += "\": ";
    out_ += jsonValue;
  }
  void close() {
    out_ += '\n';
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += '}';
  }

 private:
  std::string& out_;
  int indent_;
  bool first_ = true;
};

}  // namespace

std::string summaryJson(const RunSummary& s) {
  std::string out;
  ObjectWriter root(out, 0);
  root.field("format_version", "1");
  root.field("complete", s.complete ? "true" : "false");
  root.field("source", quoted(s.stats.source));
  root.field("started_at", s.stats.startedAt.empty() ? "null" : quoted(s.stats.startedAt));
  root.field("frames", std::to_string(s.stats.frames));
  root.field("frames_dropped", std::to_string(s.stats.framesDropped));
  root.field("rings", std::to_string(s.rings));
  root.field("valid_rings", std::to_string(s.validRings));
  root.field("fps", number(s.stats.fps, 2));
  root.field("wall_time_s", number(s.stats.wallTimeS, 3));
  root.field("start_distance_mm", number(s.startDistanceMm, 3));
  root.field("end_distance_mm", number(s.endDistanceMm, 3));
  root.field("length_mm", number(s.lengthMm(), 3));
  root.field("nominal_diameter_mm", number(s.nominalDiameterMm, 3));
  root.field("mean_diameter_mm", number(s.meanDiameterMm, 3));
  root.field("min_diameter_mm", number(s.minDiameterMm, 3));
  root.field("max_diameter_mm", number(s.maxDiameterMm, 3));
  root.field("max_ovality_pct", number(s.maxOvalityPct, 3));
  root.field("mean_ovality_pct", number(s.meanOvalityPct, 3));
  root.field("mean_coverage_pct", number(s.meanCoveragePct, 2));
  root.field("min_area_mm2", number(s.minAreaMm2, 1));
  root.field("mean_area_mm2", number(s.meanAreaMm2, 1));
  root.field("max_capacity_loss_pct", number(s.maxCapacityLossPct, 3));
  root.field("mean_capacity_loss_pct", number(s.meanCapacityLossPct, 3));
  root.field("defects", std::to_string(s.defects));
  root.field("cavities", std::to_string(s.cavities));
  root.field("protrusions", std::to_string(s.protrusions));
  root.field("deepest_cavity_mm", number(s.deepestCavityMm, 2));
  root.field("largest_protrusion_mm", number(s.largestProtrusionMm, 2));
  root.field("defects_dropped", std::to_string(s.defectsDropped));
  std::string segmentation;
  ObjectWriter grid(segmentation, 2);
  grid.field("clock_bin_deg", number(s.clockBinDeg, 3));
  grid.field("row_mm", number(s.rowMm, 3));
  grid.field("threshold_mm", number(s.thresholdMm, 3));
  grid.field("extent_threshold_mm", number(s.extentThresholdMm, 3));
  grid.field("min_area_mm2", number(s.minAreaMm2Threshold, 3));
  grid.field("shape_harmonics", std::to_string(s.shapeHarmonics));
  grid.field("points_binned", std::to_string(s.pointsBinned));
  grid.field("spikes_rejected", std::to_string(s.spikesRejected));
  grid.field("points_late", std::to_string(s.pointsLate));
  grid.field("min_point_quality", number(s.minPointQuality, 2));
  grid.field("points_low_quality", std::to_string(s.pointsLowQuality));
  grid.close();
  root.field("segmentation", segmentation);
  root.field("map_vertices", std::to_string(s.mapVertices));
  root.field("map_faces", std::to_string(s.mapFaces));
  root.close();
  out += '\n';
  return out;
}

}  // namespace pipescan::report
