#include "pipescan/report/run_summary.h"

#include <cstdio>
#include <utility>

#include "pipescan/common/utf8_text.h"

namespace pipescan::report {

namespace {

// A JSON string of `text`; bytes that are not UTF-8 become U+FFFD, so the file stays UTF-8.
std::string quoted(const std::string& rawText) {
  const std::string text = wellFormedUtf8(rawText);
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

// One JSON object's members, written in call order. Numbers go through the one formatter
// (common/finite_number.h); one that cannot be written becomes null and is named once in
// `warnings` as "summary.json <path>".
class ObjectWriter {
 public:
  ObjectWriter(std::string& out, int indent, NumberWarnings& warnings, std::string path)
      : out_(out), indent_(indent), warnings_(warnings), path_(std::move(path)) {
    out_ += "{";
  }
  void field(const char* key, const std::string& jsonValue) {
    out_ += first_ ? "\n" : ",\n";
    first_ = false;
    out_.append(static_cast<std::size_t>(indent_ + 2), ' ');
    out_ += '"';
    out_ += key;
    out_ += "\": ";
    out_ += jsonValue;
  }
  void number(const char* key, double value, int decimals) {
    std::string text;
    if (!appendFiniteNumber(text, value, decimals)) {
      warnings_.report("summary.json " + path_ + key, value, "null");
      text = "null";
    }
    field(key, text);
  }
  /// An unknown figure (nullopt) is null without a warning: nothing went wrong.
  void number(const char* key, const std::optional<double>& value, int decimals) {
    if (value) {
      number(key, *value, decimals);
    } else {
      field(key, "null");
    }
  }
  void close() {
    out_ += '\n';
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += '}';
  }

 private:
  std::string& out_;
  int indent_;
  NumberWarnings& warnings_;
  std::string path_;
  bool first_ = true;
};

// The wheel-slip stretches as a JSON array of objects (slip.csv's columns).
std::string slipStretchesJson(const std::vector<profile::WheelSlip>& stretches,
                              NumberWarnings& warnings) {
  if (stretches.empty()) return "[]";
  std::string out = "[";
  for (std::size_t i = 0; i < stretches.size(); ++i) {
    const profile::WheelSlip& slip = stretches[i];
    out += i == 0 ? "\n    " : ",\n    ";
    ObjectWriter item(out, 4, warnings, "slip_stretches[" + std::to_string(i) + "].");
    item.number("from_distance_mm", slip.fromDistanceMm, 1);
    item.number("to_distance_mm", slip.toDistanceMm, 1);
    item.number("encoder_travel_mm", slip.encoderTravelMm, 1);
    item.number("visual_travel_mm", slip.visualTravelMm, 1);
    item.number("slip_pct", slip.slipPct(), 2);
    item.field("open", slip.open ? "true" : "false");
    item.close();
  }
  out += "\n  ]";
  return out;
}

}  // namespace

std::string summaryJson(const RunSummary& summary) {
  NumberWarnings warnings;
  return summaryJson(summary, warnings);
}

std::string summaryJson(const RunSummary& s, NumberWarnings& warnings) {
  std::string out;
  ObjectWriter root(out, 0, warnings, "");
  root.field("format_version", "1");
  root.field("complete", s.complete ? "true" : "false");
  root.field("source", quoted(s.stats.source));
  root.field("started_at", s.stats.startedAt.empty() ? "null" : quoted(s.stats.startedAt));
  root.field("frames", std::to_string(s.stats.frames));
  root.field("frames_dropped", std::to_string(s.stats.framesDropped));
  root.field("rings", std::to_string(s.rings));
  root.field("valid_rings", std::to_string(s.validRings));
  root.number("fps", s.stats.fps, 2);
  root.number("wall_time_s", s.stats.wallTimeS, 3);
  root.number("start_distance_mm", s.startDistanceMm, 3);
  root.number("end_distance_mm", s.endDistanceMm, 3);
  root.number("length_mm", s.lengthMm(), 3);
  root.number("nominal_diameter_mm", s.nominalDiameterMm, 3);
  root.number("mean_diameter_mm", s.meanDiameterMm, 3);
  root.number("min_diameter_mm", s.minDiameterMm, 3);
  root.number("max_diameter_mm", s.maxDiameterMm, 3);
  root.number("max_ovality_pct", s.maxOvalityPct, 3);
  root.number("mean_ovality_pct", s.meanOvalityPct, 3);
  root.number("mean_coverage_pct", s.meanCoveragePct, 2);
  root.number("min_area_mm2", s.minAreaMm2, 1);
  root.number("mean_area_mm2", s.meanAreaMm2, 1);
  root.number("max_capacity_loss_pct", s.maxCapacityLossPct, 3);
  root.number("mean_capacity_loss_pct", s.meanCapacityLossPct, 3);
  root.field("defects", std::to_string(s.defects));
  root.field("cavities", std::to_string(s.cavities));
  root.field("protrusions", std::to_string(s.protrusions));
  root.number("deepest_cavity_mm", s.deepestCavityMm, 2);
  root.number("largest_protrusion_mm", s.largestProtrusionMm, 2);
  root.field("defects_dropped", std::to_string(s.defectsDropped));
  std::string segmentation;
  ObjectWriter grid(segmentation, 2, warnings, "segmentation.");
  grid.number("clock_bin_deg", s.clockBinDeg, 3);
  grid.number("row_mm", s.rowMm, 3);
  grid.number("threshold_mm", s.thresholdMm, 3);
  grid.number("extent_threshold_mm", s.extentThresholdMm, 3);
  grid.number("min_area_mm2", s.minAreaMm2Threshold, 3);
  grid.field("shape_harmonics", std::to_string(s.shapeHarmonics));
  grid.field("points_binned", std::to_string(s.pointsBinned));
  grid.field("spikes_rejected", std::to_string(s.spikesRejected));
  grid.field("points_late", std::to_string(s.pointsLate));
  grid.number("min_point_quality", s.minPointQuality, 2);
  grid.field("points_low_quality", std::to_string(s.pointsLowQuality));
  grid.close();
  root.field("segmentation", segmentation);
  root.field("map_vertices", std::to_string(s.mapVertices));
  root.field("map_faces", std::to_string(s.mapFaces));
  root.field("slip_stretches", slipStretchesJson(s.slipStretches, warnings));
  root.close();
  out += '\n';
  return out;
}

}  // namespace pipescan::report
