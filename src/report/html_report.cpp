#include "pipescan/report/html_report.h"

#include <cmath>
#include <cstdio>

#include "pipescan/common/utf8_text.h"

namespace pipescan::report {

namespace {

const char* const kUnknownText = "\u2013";  // "–", UTF-8

}  // namespace

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t triple =
        (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16) |
        (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8) |
        static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += kAlphabet[(triple >> 6) & 63];
    out += kAlphabet[triple & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t triple = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2)
      triple |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += rest == 2 ? kAlphabet[(triple >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string htmlEscape(std::string_view rawText) {
  // Bytes that are not UTF-8 become U+FFFD and control characters (NUL, ESC, ...) other than
  // tab and line breaks are dropped: HTML allows neither, and report.html must stay UTF-8.
  const std::string text = wellFormedUtf8(rawText);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      case '\t':
      case '\n':
      case '\r':
        out += c;
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == '\x7f') break;
        out += c;
    }
  }
  return out;
}

std::string clockText(double clockDeg) {
  if (!std::isfinite(clockDeg)) return kUnknownText;
  // 360 deg = 12 h = 720 min; fmod first so that lround gets a number it can represent.
  long minutes = std::lround(std::fmod(clockDeg, 360.0) * 2.0) % 720;
  if (minutes < 0) minutes += 720;
  long hours = minutes / 60;
  if (hours == 0) hours = 12;
  char text[8];
  std::snprintf(text, sizeof(text), "%02ld:%02ld", hours, minutes % 60);
  return text;
}

namespace {

// The page's numbers: through the one formatter; one that cannot be written shows as "–" and
// is named once as "report.html <what>".
class HtmlNumbers {
 public:
  explicit HtmlNumbers(NumberWarnings& warnings) : warnings_(warnings) {}
  std::string operator()(const char* what, double number, int decimals) {
    std::string text;
    if (appendFiniteNumber(text, number, decimals)) return text;
    warnings_.report(std::string("report.html ") + what, number, "\"-\"");
    return "&ndash;";
  }
  // With its unit; an unknown figure (nullopt) is "–" without a warning.
  std::string operator()(const char* what, const std::optional<double>& number, int decimals,
                         const char* unit) {
    if (!number) return "&ndash;";
    std::string text;
    if (!appendFiniteNumber(text, *number, decimals)) {
      warnings_.report(std::string("report.html ") + what, *number, "\"-\"");
      return "&ndash;";
    }
    return text + (unit[0] != '\0' ? "&nbsp;" : "") + unit;
  }

 private:
  NumberWarnings& warnings_;
};

void row(std::string& out, const std::string& label, const std::string& content) {
  out += "<tr><th scope=\"row\">" + label + "</th><td>" + content + "</td></tr>\n";
}

std::string image(const std::string& png, const std::string& alt, const char* cssClass) {
  return "<img class=\"" + std::string(cssClass) + "\" alt=\"" + htmlEscape(alt) +
         "\" src=\"data:image/png;base64," + base64(png) + "\">";
}

constexpr const char* kStyle = R"(
  :root { color-scheme: light; }
  body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; color: #222; margin: 24px auto;
         max-width: 1100px; padding: 0 16px; font-size: 14px; line-height: 1.4; }
  header { border-bottom: 3px solid #2166ac; margin-bottom: 16px; }
  h1 { font-size: 24px; margin: 0 0 4px 0; }
  h2 { font-size: 18px; margin: 24px 0 8px 0; border-bottom: 1px solid #ccc; }
  .meta { color: #555; margin: 0 0 8px 0; }
  .status { display: inline-block; padding: 1px 8px; border-radius: 3px; font-weight: bold; }
  .status.partial { background: #fddbc7; color: #67001f; }
  .status.complete { background: #d1e5f0; color: #053061; }
  table { border-collapse: collapse; }
  th, td { padding: 3px 10px; text-align: left; vertical-align: top; }
  table.summary th { font-weight: normal; color: #555; }
  table.summary td { font-weight: bold; }
  .columns { display: flex; gap: 32px; flex-wrap: wrap; }
  table.defects { width: 100%; }
  table.defects thead th { background: #eee; border-bottom: 2px solid #999; }
  table.defects td { border-bottom: 1px solid #ddd; font-variant-numeric: tabular-nums; }
  table.defects td.number { text-align: right; }
  .cavity { color: #b2182b; font-weight: bold; }
  .protrusion { color: #2166ac; font-weight: bold; }
  figure { margin: 0 0 16px 0; break-inside: avoid; page-break-inside: avoid; }
  figcaption { color: #555; font-size: 12px; margin-top: 4px; }
  figure.map { text-align: center; }
  figure.map figcaption { text-align: left; }
  img { max-width: 100%; height: auto; border: 1px solid #ddd; }
  img.map { max-height: 1000px; width: auto; }
  footer { margin-top: 24px; color: #777; font-size: 12px; border-top: 1px solid #ccc; }
  @page { size: A4; margin: 12mm; }
  @media print {
    body { margin: 0; max-width: none; font-size: 11px; }
    h2 { break-after: avoid; page-break-after: avoid; }
    thead { display: table-header-group; }
    tr { break-inside: avoid; page-break-inside: avoid; }
    img.map { max-height: 240mm; }
    figure.map { break-before: page; page-break-before: always; }
  }
)";

// Wheel slip: where the encoder ran ahead of the wall seen by the colour camera, and how far
// the distances were corrected there.
template <typename Value>
void appendSlipSection(std::string& out, const std::vector<profile::WheelSlip>& stretches,
                       Value& value) {
  out += "<section>\n<h2>Wheel slip</h2>\n";
  if (stretches.empty()) {
    out +=
        "<p>No wheel slip found: the encoder agreed with the wall's motion seen by the colour "
        "camera (or the run had no colour images).</p>\n</section>\n";
    return;
  }
  out +=
      "<table class=\"defects\">\n<thead><tr><th>Distance (m)</th><th>Encoder (mm)</th>"
      "<th>Visual (mm)</th><th>Slip (%)</th></tr></thead>\n<tbody>\n";
  for (const profile::WheelSlip& slip : stretches) {
    out += "<tr><td class=\"number\">" + value("slip start", slip.fromDistanceMm / 1000.0, 3) +
           " &ndash; " + value("slip end", slip.toDistanceMm / 1000.0, 3) +
           (slip.open ? " (run ended slipping)" : "") + "</td>";
    out +=
        "<td class=\"number\">" + value("slip encoder travel", slip.encoderTravelMm, 0) + "</td>";
    out += "<td class=\"number\">" + value("slip visual travel", slip.visualTravelMm, 0) + "</td>";
    out += "<td class=\"number\">" + value("slip", slip.slipPct(), 1) + "</td></tr>\n";
  }
  out += "</tbody>\n</table>\n";
  out +=
      "<p class=\"meta\">Where the wheels slipped the distances follow the colour camera's "
      "visual odometry of the wall instead of the encoder (slip.csv).</p>\n</section>\n";
}

}  // namespace

std::string reportHtml(const std::string& title, const RunSummary& summary,
                       const std::vector<map::Defect>& defects, const ReportImages& images) {
  NumberWarnings warnings;
  return reportHtml(title, summary, defects, images, warnings);
}

std::string reportHtml(const std::string& title, const RunSummary& s,
                       const std::vector<map::Defect>& defects, const ReportImages& images,
                       NumberWarnings& warnings) {
  HtmlNumbers value(warnings);
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<title>" + htmlEscape(title) + " &ndash; " + htmlEscape(s.stats.source) + "</title>\n";
  out += "<style>";
  out += kStyle;
  out += "</style>\n</head>\n<body>\n<header>\n<h1>" + htmlEscape(title) + "</h1>\n";
  out += "<p class=\"meta\">Source: <b>" +
         htmlEscape(s.stats.source.empty() ? "unnamed" : s.stats.source) + "</b>";
  if (!s.stats.startedAt.empty()) out += " &middot; started " + htmlEscape(s.stats.startedAt);
  out += s.complete
             ? " &middot; <span class=\"status complete\">complete run</span>"
             : " &middot; <span class=\"status partial\">snapshot of a run in progress</span>";
  out += "</p>\n</header>\n";

  // Summary: the pipe on the left, the run on the right.
  out += "<section>\n<h2>Summary</h2>\n<div class=\"columns\">\n<table class=\"summary\">\n";
  const std::optional<double> lengthM =
      s.lengthMm() ? std::optional<double>(*s.lengthMm() / 1000.0) : std::nullopt;
  row(out, "Length scanned", value("length scanned", lengthM, 3, "m"));
  row(out, "Nominal diameter", value("nominal diameter", s.nominalDiameterMm, 1, "mm"));
  row(out, "Mean diameter", value("mean diameter", s.meanDiameterMm, 2, "mm"));
  row(out, "Min / max diameter",
      value("min diameter", s.minDiameterMm, 2, "mm") + " / " +
          value("max diameter", s.maxDiameterMm, 2, "mm"));
  row(out, "Max / mean ovality",
      value("max ovality", s.maxOvalityPct, 2, "%") + " / " +
          value("mean ovality", s.meanOvalityPct, 2, "%"));
  row(out, "Min cross-section area", value("min cross-section area", s.minAreaMm2, 0, "mm&sup2;"));
  row(out, "Capacity loss max / mean",
      value("max capacity loss", s.maxCapacityLossPct, 2, "%") + " / " +
          value("mean capacity loss", s.meanCapacityLossPct, 2, "%"));
  row(out, "Defects",
      std::to_string(s.defects) + " (" + std::to_string(s.cavities) + " cavities, " +
          std::to_string(s.protrusions) + " protrusions)");
  row(out, "Deepest cavity", value("deepest cavity", s.deepestCavityMm, 1, "mm"));
  row(out, "Largest protrusion",
      value("largest protrusion",
            s.largestProtrusionMm ? std::optional<double>(-*s.largestProtrusionMm) : std::nullopt,
            1, "mm"));
  out += "</table>\n<table class=\"summary\">\n";
  row(out, "Frames",
      std::to_string(s.stats.frames) +
          (s.stats.framesDropped > 0 ? " (" + std::to_string(s.stats.framesDropped) + " dropped)"
                                     : ""));
  row(out, "Valid rings", std::to_string(s.validRings) + " of " + std::to_string(s.rings));
  row(out, "Mean coverage", value("mean coverage", s.meanCoveragePct, 1, "%"));
  row(out, "Processing rate",
      value("processing rate", std::optional<double>(s.stats.fps), 1, "fps"));
  row(out, "Processing time",
      value("processing time", std::optional<double>(s.stats.wallTimeS), 1, "s"));
  row(out, "Defect threshold",
      value("defect threshold", s.thresholdMm, 2) + "&nbsp;mm (extent " +
          value("extent threshold", s.extentThresholdMm, 2) + "&nbsp;mm, min " +
          value("min defect area", s.minAreaMm2Threshold, 0) + "&nbsp;mm&sup2;)");
  row(out, "Map grid",
      value("map grid clock bin", s.clockBinDeg, 2) + "&deg; &times; " +
          value("map grid row", s.rowMm, 2) + "&nbsp;mm");
  out += "</table>\n</div>\n</section>\n";

  // Defect table.
  out += "<section>\n<h2>Defects</h2>\n";
  if (defects.empty()) {
    out += "<p>No defect found: no region of the wall departs from its fitted shape by " +
           value("defect threshold", s.thresholdMm, 1) + "&nbsp;mm or more.</p>\n";
  } else {
    out +=
        "<table class=\"defects\">\n<thead><tr><th>#</th><th>Distance (m)</th>"
        "<th>Clock</th><th>Kind</th><th>Depth (mm)</th><th>Length &times; width (mm)</th>"
        "<th>Area (mm&sup2;)</th></tr></thead>\n<tbody>\n";
    for (const map::Defect& d : defects) {
      const bool cavity = d.kind == map::DefectKind::Cavity;
      out += "<tr><td class=\"number\">" + std::to_string(d.id) + "</td>";
      out += "<td class=\"number\">" + value("defect start", d.startMm / 1000.0, 3) + " &ndash; " +
             value("defect end", d.endMm / 1000.0, 3) + "</td>";
      out += "<td>" + clockText(d.clockFromDeg) + " &ndash; " + clockText(d.clockToDeg) +
             " <small>(peak " + clockText(d.peakClockDeg) + ")</small></td>";
      out += std::string("<td class=\"") +
             (cavity ? "cavity\">cavity" : "protrusion\">protrusion") + "</td>";
      // Depth: how far the wall departs, as a positive number; the kind says which way.
      out += "<td class=\"number\">" + value("defect depth", std::abs(d.peakMm), 1) + "</td>";
      out += "<td class=\"number\">" + value("defect length", d.lengthMm(), 0) + " &times; " +
             value("defect width", d.widthMm, 0) + "</td>";
      out += "<td class=\"number\">" + value("defect area", d.areaMm2, 0) + "</td></tr>\n";
    }
    out += "</tbody>\n</table>\n";
    out +=
        "<p class=\"meta\">Distance along the pipe from the start of the run; clock position "
        "looking in the direction of travel (12:00 = top, 03:00 = right). Depth is the peak "
        "departure from the wall's fitted shape; a cavity lies outside the wall (material loss, "
        "hole), a protrusion inside it (deposit, intrusion).</p>\n";
  }
  out += "</section>\n";

  appendSlipSection(out, s.slipStretches, value);

  out += "<section class=\"pictures\">\n<h2>Wall maps</h2>\n";
  out += "<figure class=\"map\">" +
         image(images.heatmapPng, "Heat map of the radial wall deviation", "map") +
         "<figcaption>Radial deviation from round, unrolled: clock position across, distance "
         "down. Red: wall further out (cavity), blue: further in (protrusion). Boxes: defects by "
         "number (segmented on the deviation from the fitted oval, so ovality is not boxed)."
         "</figcaption></figure>\n";
  out += "<figure class=\"map\">" +
         image(images.texturePng, "Unrolled colour image of the wall", "map") +
         "<figcaption>Wall colour from the colour camera, same axes.</figcaption></figure>\n";
  out += "<h2>Diameter and ovality</h2>\n";
  out += "<figure>" + image(images.profilePng, "Diameter and ovality along the pipe", "plot") +
         "<figcaption>Mean fitted diameter with the min&ndash;max band through the centre; ASTM "
         "F1216 ovality.</figcaption></figure>\n</section>\n";
  out += "<footer>pipescan &middot; " + std::to_string(s.mapVertices) + " map vertices, " +
         std::to_string(s.mapFaces) +
         " faces &middot; files: profiles.csv, defects.csv, slip.csv, map.ply, "
         "summary.json, heatmap.png, texture.png, profile.png</footer>\n";
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace pipescan::report
