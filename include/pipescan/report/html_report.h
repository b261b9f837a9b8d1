#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "pipescan/common/finite_number.h"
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
/// print on A4. Text from the caller (title, source) is HTML-escaped. The page is UTF-8 without
/// NUL or other control bytes whatever the input. Numbers are written by appendFiniteNumber
/// (fixed-point, scientific from 1e15 on); an unknown figure shows as "–", and so does a NaN or
/// infinite one, which `warnings` names once ("report.html mean diameter").
/// Thread-compatible (`warnings`).
std::string reportHtml(const std::string& title, const RunSummary& summary,
                       const std::vector<map::Defect>& defects, const ReportImages& images,
                       NumberWarnings& warnings);
/// As above, warning on stderr.
std::string reportHtml(const std::string& title, const RunSummary& summary,
                       const std::vector<map::Defect>& defects, const ReportImages& images);

/// A clock position as a clock-face time "hh:mm" (12:00 at the top, 03:00 at the right; one
/// degree is two minutes), rounded to the minute; any finite angle (taken modulo 360); "–" for
/// NaN and infinities.
std::string clockText(double clockDeg);

/// RFC 4648 base64 of `bytes` (with padding).
std::string base64(std::string_view bytes);

/// `text` with &, <, >, " and ' replaced by HTML entities, bytes that are not UTF-8 replaced by
/// U+FFFD and control characters other than tab, CR and LF left out.
std::string htmlEscape(std::string_view text);

}  // namespace pipescan::report
