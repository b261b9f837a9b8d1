// Every number pipescan writes into a text file (summary.json, profiles.csv, defects.csv,
// report.html, the pictures) is finite and correctly formatted, or the file's "unknown" with
// one warning naming the field: 1e60, 1e300, -1e300, NaN, infinities, denormals and -0.0 in
// every writer.
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/common/finite_number.h"
#include "pipescan/common/utf8_text.h"
#include "pipescan/map/profile_series.h"
#include "pipescan/report/html_report.h"
#include "pipescan/report/profile_plot.h"
#include "pipescan/report/run_summary.h"
#include "pipescan/report/scan_output.h"
#include "pipescan/report/table_files.h"
#include "report/json_reader.h"
#include "report/scan_run.h"
#include "support/temp_dir.h"

using pipescan::NumberWarnings;
using pipescan::testing::JsonReader;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDenormal = std::numeric_limits<double>::denorm_min();

// The probe's values: what a writer must survive.
const std::vector<double> kHostile = {1e60,
                                      1e300,
                                      -1e300,
                                      kNaN,
                                      kInf,
                                      -kInf,
                                      kDenormal,
                                      -kDenormal,
                                      -0.0,
                                      1e15,
                                      -1e15,
                                      999999.999,
                                      1.7976931348623157e308,
                                      -1e-9};

std::string text(double value, int decimals) {
  return pipescan::finiteNumberText(value, decimals).value_or("<none>");
}

// A number as RFC 8259 writes it: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
bool isJsonNumber(const std::string& s) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i > start;
  };
  if (i < s.size() && s[i] == '-') ++i;
  if (i < s.size() && s[i] == '0') {
    ++i;
  } else if (!digits()) {
    return false;
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    if (!digits()) return false;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == s.size();
}

// An independent UTF-8 check (RFC 3629 table), so that the writer's own decoder is not what
// tests it.
bool isUtf8(const std::string& s) {
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const auto continuation = [&](std::size_t k) { return k < s.size() && (byte(k) & 0xC0) == 0x80; };
  while (i < s.size()) {
    const unsigned char b = byte(i);
    if (b < 0x80) {
      ++i;
    } else if (b >= 0xC2 && b <= 0xDF && continuation(i + 1)) {
      i += 2;
    } else if (b >= 0xE0 && b <= 0xEF && continuation(i + 1) && continuation(i + 2)) {
      const unsigned char b1 = byte(i + 1);
      if ((b == 0xE0 && b1 < 0xA0) || (b == 0xED && b1 > 0x9F)) return false;
      i += 3;
    } else if (b >= 0xF0 && b <= 0xF4 && continuation(i + 1) && continuation(i + 2) &&
               continuation(i + 3)) {
      const unsigned char b1 = byte(i + 1);
      if ((b == 0xF0 && b1 < 0x90) || (b == 0xF4 && b1 > 0x8F)) return false;
      i += 4;
    } else {
      return false;
    }
  }
  return true;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, separator)) fields.push_back(field);
  if (!line.empty() && line.back() == separator) fields.emplace_back();
  return fields;
}

// A NumberWarnings that keeps its lines.
struct CapturedWarnings {
  std::vector<std::string> lines;
  NumberWarnings warnings{[this](const std::string& line) { lines.push_back(line); }};
};

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

}  // namespace

TEST_CASE("the number formatter writes fixed-point, scientific from 1e15, never garbage",
          "[report][numbers]") {
  CHECK(text(300.1234, 3) == "300.123");
  CHECK(text(-2.5, 1) == "-2.5");
  CHECK(text(12.3456, 0) == "12");
  CHECK(text(0.125, 2) == "0.12");  // exactly representable: round half to even
  // No sign on a value that rounds to zero.
  CHECK(text(-0.0, 3) == "0.000");
  CHECK(text(-1e-9, 3) == "0.000");
  CHECK(text(kDenormal, 3) == "0.000");
  CHECK(text(-kDenormal, 2) == "0.00");
  CHECK(text(-0.0004, 3) == "0.000");
  CHECK(text(-0.0005001, 3) == "-0.001");
  // Up to 1e15 fixed-point, every digit of the double; from there the shortest exact text.
  CHECK(text(123456789012345.0, 1) == "123456789012345.0");
  CHECK(text(999999999999999.875, 3) == "999999999999999.875");
  CHECK(text(1e15, 3) == "1e+15");
  CHECK(text(1e60, 3) == "1e+60");
  CHECK(text(1e300, 3) == "1e+300");
  CHECK(text(-1e300, 3) == "-1e+300");
  CHECK(text(1.2345e20, 0) == "1.2345e+20");
  CHECK(text(1.7976931348623157e308, 3) == "1.7976931348623157e+308");
  // Decimals are clamped to 0..9.
  CHECK(text(1.5, 20) == "1.500000000");
  CHECK(text(1.25, -3) == "1");
  // NaN and the infinities are not numbers: nothing is written.
  for (const double value : {kNaN, -kNaN, kInf, -kInf}) {
    std::string out = "x,";
    CHECK_FALSE(pipescan::appendFiniteNumber(out, value, 3));
    CHECK(out == "x,");
    CHECK_FALSE(pipescan::finiteNumberText(value, 3).has_value());
  }
}

TEST_CASE("every finite double reads back from its text and is a JSON number",
          "[report][numbers]") {
  std::mt19937_64 random(11);
  std::vector<double> values = kHostile;
  for (int i = 0; i < 20000; ++i) {
    // Random bit patterns cover every exponent, denormals and both signs.
    values.push_back(std::bit_cast<double>(random()));
  }
  int checked = 0;
  for (const double value : values) {
    for (const int decimals : {0, 1, 3, 9}) {
      const auto written = pipescan::finiteNumberText(value, decimals);
      REQUIRE(written.has_value() == std::isfinite(value));
      if (!written) continue;
      INFO(*written << " for " << pipescan::numberForMessage(value) << ", " << decimals);
      CHECK(written->size() <= 32);
      CHECK(isJsonNumber(*written));
      const double back = std::strtod(written->c_str(), nullptr);
      if (std::abs(value) >= pipescan::kScientificFromMagnitude) {
        CHECK(back == value);  // shortest round trip: exact
      } else {
        // Fixed-point: off by at most half the last digit (and the double's own spacing).
        const double halfDigit = 0.5 * std::pow(10.0, -decimals);
        CHECK(std::abs(back - value) <= halfDigit * (1.0 + 1e-9) + 2.0 * std::abs(value) * 1e-16);
      }
      ++checked;
    }
  }
  CHECK(checked > 20000);
}

TEST_CASE("numbers in messages are short and exact", "[report][numbers]") {
  CHECK(pipescan::numberForMessage(0.1) == "0.1");
  CHECK(pipescan::numberForMessage(1e300) == "1e+300");
  CHECK(pipescan::numberForMessage(kNaN) == "nan");
  CHECK(pipescan::numberForMessage(-kInf) == "-inf");
  CHECK(pipescan::numberForMessage(-0.0) == "-0");
  CHECK(pipescan::numberForMessage(-1.7976931348623157e308).size() <= 24);
}

TEST_CASE("an unwritable field is named once, however often it comes", "[report][numbers]") {
  CapturedWarnings captured;
  for (int i = 0; i < 1000; ++i) captured.warnings.report("profiles.csv ovality_pct", kNaN, "x");
  captured.warnings.report("summary.json fps", kInf, "null");
  REQUIRE(captured.lines.size() == 2);
  CHECK(captured.lines[0] ==
        "profiles.csv ovality_pct: nan is not a finite number; written as x (said once per field)");
  CHECK_THAT(captured.lines[1], Catch::Contains("summary.json fps: inf"));
  CHECK(captured.warnings.reports() == 1001);
  CHECK(captured.warnings.fields().size() == 2);
}

TEST_CASE("summary.json stays valid JSON with hostile numbers in every field",
          "[report][numbers]") {
  for (const double value : kHostile) {
    INFO("value " << pipescan::numberForMessage(value));
    pipescan::report::RunSummary s;
    s.stats.source = "probe";
    s.stats.fps = s.stats.wallTimeS = value;
    for (auto* field : {&s.nominalDiameterMm, &s.meanDiameterMm, &s.minDiameterMm, &s.maxDiameterMm,
                        &s.maxOvalityPct, &s.meanOvalityPct, &s.meanCoveragePct, &s.minAreaMm2,
                        &s.meanAreaMm2, &s.maxCapacityLossPct, &s.meanCapacityLossPct,
                        &s.startDistanceMm, &s.deepestCavityMm, &s.largestProtrusionMm}) {
      *field = value;
    }
    s.endDistanceMm = value;
    s.clockBinDeg = s.rowMm = s.thresholdMm = s.extentThresholdMm = s.minAreaMm2Threshold =
        s.minPointQuality = value;
    CapturedWarnings captured;
    const std::string json = pipescan::report::summaryJson(s, captured.warnings);
    CHECK(json.find('\0') == std::string::npos);
    CHECK(isUtf8(json));
    const auto parsed = JsonReader::parse(json);  // throws on anything that is not JSON
    const auto& root = parsed.object();
    const auto& grid = root.at("segmentation").object();
    for (const char* key : {"fps", "wall_time_s", "mean_diameter_mm", "max_ovality_pct",
                            "start_distance_mm", "deepest_cavity_mm", "min_area_mm2"}) {
      INFO(key);
      if (std::isfinite(value)) {
        REQUIRE(root.at(key).isNumber());
        if (std::abs(value) >= 1e15) CHECK(root.at(key).number() == value);
        if (std::abs(value) < 1e-3) CHECK_FALSE(std::signbit(root.at(key).number()));
      } else {
        CHECK(root.at(key).isNull());
      }
    }
    CHECK(grid.at("threshold_mm").isNull() == !std::isfinite(value));
    // length_mm = end - start: 0, or NaN for infinities (inf - inf), both written honestly.
    CHECK((root.at("length_mm").isNull() || root.at("length_mm").number() == 0.0));
    if (std::isfinite(value)) {
      CHECK(captured.lines.empty());
    } else {
      // One line per field that could not be written, each naming it.
      CHECK(captured.lines.size() == captured.warnings.fields().size());
      CHECK(captured.warnings.fields().count("summary.json mean_diameter_mm") == 1);
      CHECK(captured.warnings.fields().count("summary.json segmentation.threshold_mm") == 1);
    }
  }
}

TEST_CASE("profiles.csv and defects.csv keep their columns with hostile numbers",
          "[report][numbers]") {
  const std::size_t profileColumns =
      split(std::string(pipescan::report::kProfilesCsvHeader), ',').size();
  const std::size_t defectColumns =
      split(std::string(pipescan::report::kDefectsCsvHeader), ',').size();
  CapturedWarnings captured;
  std::vector<pipescan::map::Defect> defects;
  for (const double value : kHostile) {
    INFO("value " << pipescan::numberForMessage(value));
    pipescan::profile::RingScan ring;
    ring.frameIndex = 7;
    ring.valid = true;
    ring.distanceMm = ring.diameterMm = ring.minDiameterMm = ring.maxDiameterMm = value;
    ring.ovalityPct = ring.coveragePct = value;
    ring.centerMm = {value, value, value};
    ring.encoderDistanceMm = value;
    std::string row;
    pipescan::report::appendProfileCsvRow(row, ring, captured.warnings);
    REQUIRE(row.back() == '\n');
    row.pop_back();
    const auto fields = split(row, ',');
    REQUIRE(fields.size() == profileColumns);
    constexpr std::size_t kValidColumn = 10;  // the fixed header's flag, then the additions
    constexpr std::size_t kSlipColumn = 12;   // a flag; then the wall shares (floats, 0 here)
    for (std::size_t i = kSlipColumn + 1; i < fields.size(); ++i) CHECK(fields[i] == "0.00");
    for (std::size_t i = 2; i < kSlipColumn; ++i) {
      if (i == kValidColumn) continue;
      if (!std::isfinite(value)) {
        CHECK(fields[i].empty());
        continue;
      }
      CHECK(isJsonNumber(fields[i]));  // a CSV number: same grammar, '.' as the point
      if (std::abs(value) >= 1e15) CHECK(std::strtod(fields[i].c_str(), nullptr) == value);
    }
    pipescan::map::Defect defect;
    defect.startMm = defect.endMm = defect.clockFromDeg = defect.clockToDeg = value;
    defect.peakMm = defect.areaMm2 = value;
    defects.push_back(defect);
  }
  const std::string csv = pipescan::report::defectsCsv(defects, captured.warnings);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  CHECK(line == pipescan::report::kDefectsCsvHeader);
  std::size_t rows = 0;
  while (std::getline(lines, line)) {
    CHECK(split(line, ',').size() == defectColumns);
    ++rows;
  }
  CHECK(rows == kHostile.size());
  CHECK(csv.find("nan") == std::string::npos);
  CHECK(csv.find("inf") == std::string::npos);
  // NaN, inf and -inf in 8 + 1 (encoder_distance_mm) profile and 6 defect columns: each
  // column named once.
  CHECK(captured.lines.size() == 9 + 6);
  CHECK(captured.warnings.fields().count("profiles.csv diameter_mm") == 1);
  CHECK(captured.warnings.fields().count("defects.csv peak_mm") == 1);
}

TEST_CASE("report.html is UTF-8 without NUL, with a dash for what cannot be written",
          "[report][numbers]") {
  for (const double value : kHostile) {
    INFO("value " << pipescan::numberForMessage(value));
    pipescan::report::RunSummary s;
    // A source name that is not UTF-8 and holds a NUL and an escape sequence.
    s.stats.source = std::string("run \xff\xfe\0 \x1b[2J <b>", 16);
    s.stats.fps = s.stats.wallTimeS = value;
    s.meanDiameterMm = s.minDiameterMm = s.maxDiameterMm = s.maxOvalityPct = value;
    s.startDistanceMm = 0.0;
    s.endDistanceMm = value;
    s.thresholdMm = s.clockBinDeg = s.rowMm = value;
    pipescan::map::Defect defect;
    defect.id = 1;
    defect.startMm = defect.endMm = defect.peakMm = defect.widthMm = defect.areaMm2 = value;
    defect.clockFromDeg = defect.clockToDeg = defect.peakClockDeg = value;
    CapturedWarnings captured;
    const std::string html = pipescan::report::reportHtml(
        "Probe \xc0\xaf", s, {defect}, pipescan::report::ReportImages{}, captured.warnings);
    CHECK(html.find('\0') == std::string::npos);
    CHECK(html.find('\x1b') == std::string::npos);
    CHECK(isUtf8(html));
    CHECK_THAT(html, Catch::Contains("&lt;b&gt;"));  // the source's markup is escaped
    CHECK(html.find("nan") == std::string::npos);
    CHECK(html.find("inf<") == std::string::npos);
    if (std::isfinite(value)) {
      CHECK(captured.lines.empty());
      if (std::abs(value) >= 1e15) {
        CHECK_THAT(html, Catch::Contains(*pipescan::finiteNumberText(value, 2) + "&nbsp;mm"));
      }
    } else {
      CHECK_THAT(html, Catch::Contains("<td>&ndash; / &ndash;</td>"));
      CHECK(captured.warnings.fields().count("report.html mean diameter") == 1);
      CHECK(captured.warnings.fields().count("report.html defect depth") == 1);
      CHECK(captured.lines.size() == captured.warnings.fields().size());
    }
  }
}

TEST_CASE("clock times of any angle", "[report][numbers]") {
  CHECK(pipescan::report::clockText(-90.0) == "09:00");
  CHECK(pipescan::report::clockText(720.0 + 45.0) == "01:30");
  CHECK(pipescan::report::clockText(kNaN) == "\u2013");
  CHECK(pipescan::report::clockText(-kInf) == "\u2013");
  for (const double value : {1e300, -1e300, 1e60, kDenormal, -0.0}) {
    const std::string time = pipescan::report::clockText(value);
    REQUIRE(time.size() == 5);
    CHECK(time[2] == ':');
    const int hours = std::stoi(time.substr(0, 2));
    const int minutes = std::stoi(time.substr(3));
    CHECK((hours >= 1 && hours <= 12));
    CHECK((minutes >= 0 && minutes < 60));
  }
}

TEST_CASE("profile.png draws in bounded time whatever the bins hold", "[report][numbers]") {
  for (const double value : {1e20, 1e300, -1e300, kNaN, kInf}) {
    INFO("value " << pipescan::numberForMessage(value));
    std::vector<pipescan::map::ProfileBin> bins(3);
    for (std::size_t i = 0; i < bins.size(); ++i) {
      bins[i].startMm = value;  // a run 1e17 m from its start: axis steps vanish
      bins[i].lengthMm = 1.0;
      bins[i].rings = 1;
      bins[i].meanDiameterMm = bins[i].minDiameterMm = bins[i].maxDiameterMm = 300.0;
    }
    bins[1].meanDiameterMm = value;
    bins[2].maxOvalityPct = value;
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat image = pipescan::report::renderProfilePlot(bins, value);
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
    CHECK_FALSE(image.empty());
  }
}

TEST_CASE("an OUT directory from hostile rings is complete and honest", "[report][numbers]") {
  pipescan::testing::TempDir dir;
  pipescan::report::ScanOutputOptions options;
  options.nominalDiameterMm = 300.0;
  pipescan::report::ScanOutput output(dir.path(), options);
  std::mt19937 random(5);
  pipescan::testing::addRun(output, pipescan::testing::paperPipe(), 0.0, 60.0, random);
  // Rings a broken fit could give: a NaN ovality, a diameter of 1e300, -0.0 everywhere.
  pipescan::testing::RingSampling sampling;
  sampling.points = 360;
  pipescan::profile::RingScan ring =
      pipescan::testing::sampleRing(pipescan::testing::paperPipe(), 61.0, sampling, random, 61);
  ring.ovalityPct = kNaN;
  output.addRing(ring);
  ring.ovalityPct = 0.1;
  ring.diameterMm = ring.maxDiameterMm = 1e300;
  ring.frameIndex = 62;
  ring.distanceMm = 62.0;
  output.addRing(ring);
  pipescan::report::RunStats stats;
  stats.source = std::string("probe \xff", 7);
  stats.fps = kNaN;
  stats.wallTimeS = -0.0;
  output.finish(stats);

  const std::string json = readFile(dir.path() / pipescan::report::kSummaryFile);
  CHECK(isUtf8(json));
  const auto summary = JsonReader::parse(json);
  CHECK(summary.object().at("fps").isNull());
  CHECK(summary.object().at("wall_time_s").number() == 0.0);
  CHECK(summary.object().at("max_diameter_mm").number() == 1e300);
  const std::string html = readFile(dir.path() / pipescan::report::kReportFile);
  CHECK(html.find('\0') == std::string::npos);
  CHECK(isUtf8(html));
  const std::string profiles = readFile(dir.path() / pipescan::report::kProfilesFile);
  CHECK_THAT(profiles, Catch::Contains(",1e+300,"));
  CHECK(profiles.find("nan") == std::string::npos);
  std::istringstream rows(profiles);
  const std::size_t columns = split(std::string(pipescan::report::kProfilesCsvHeader), ',').size();
  for (std::string line; std::getline(rows, line);) CHECK(split(line, ',').size() == columns);
}
