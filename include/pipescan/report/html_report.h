#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "pipescan/map/defect.h"
#include "pipescan/report/run_summary.h"

namespace pipescan::report {

/// The pictures report.html inlines, as PNG file bytes.
struct ReportImages {
  std::string heatmapPng;
  std::string texturePng;
  std::string profilePng;
};

/// report.html: one self-contained page (the PNGs inlined as base64 data URIs, no external
/// resources, no scripts) with the run's summary table, the defect table (id, distance, clock
/// as hh:mm, kind, depth, size), the heat map, the texture and the profile plot, laid out to
/// print on A4. Text from the caller (title, source) is HTML-escaped.
std::string reportHtml(const std::string& title, const RunSummary& summary,
                       const std::vector<map::Defect>& defects, const ReportImages& images);

/// A clock position as a clock-face time "hh:mm" (12:00 at the top, 03:00 at the right; one
/// degree is two minutes), rounded to the minute.
std::string clockText(double clockDeg);

/// RFC 4648 base64 of `bytes` (with padding).
std::string base64(std::string_view bytes);

/// `text` with &, <, >, " and ' replaced by HTML entities.
std::string htmlEscape(std::string_view text);

}  // namespace pipescan::report
