#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/report/html_report.h"
#include "pipescan/report/run_summary.h"
#include "pipescan/report/table_files.h"
#include "report/json_reader.h"

using pipescan::testing::JsonReader;

TEST_CASE("clock positions read as clock-face times", "[report][text]") {
  CHECK(pipescan::report::clockText(0.0) == "12:00");
  CHECK(pipescan::report::clockText(90.0) == "03:00");
  CHECK(pipescan::report::clockText(180.0) == "06:00");
  CHECK(pipescan::report::clockText(270.0) == "09:00");
  CHECK(pipescan::report::clockText(45.0) == "01:30");
  CHECK(pipescan::report::clockText(15.0) == "12:30");
  CHECK(pipescan::report::clockText(359.9) == "12:00");  // 11:59.8 rounds to the hour
  CHECK(pipescan::report::clockText(359.0) == "11:58");
  CHECK(pipescan::report::clockText(360.0) == "12:00");
}

TEST_CASE("base64 and HTML escaping", "[report][text]") {
  // RFC 4648 section 10 test vectors.
  CHECK(pipescan::report::base64("") == "");
  CHECK(pipescan::report::base64("f") == "Zg==");
  CHECK(pipescan::report::base64("fo") == "Zm8=");
  CHECK(pipescan::report::base64("foo") == "Zm9v");
  CHECK(pipescan::report::base64("foob") == "Zm9vYg==");
  CHECK(pipescan::report::base64("fooba") == "Zm9vYmE=");
  CHECK(pipescan::report::base64("foobar") == "Zm9vYmFy");
  CHECK(pipescan::report::base64(std::string("\xff\x00\x80", 3)) == "/wCA");
  CHECK(pipescan::report::htmlEscape("<a href=\"x\">Tom & Jerry's</a>") ==
        "&lt;a href=&quot;x&quot;&gt;Tom &amp; Jerry&#39;s&lt;/a&gt;");
}

TEST_CASE("profiles.csv rows: valid rings in full, invalid rings without fitted values",
          "[report][text]") {
  pipescan::profile::RingScan ring;
  ring.frameIndex = 42;
  ring.timestampNs = 1'400'000'000;
  ring.distanceMm = 12.3456;
  ring.valid = true;
  ring.centerMm = {-1.5, 2.25, 250.0};
  ring.diameterMm = 300.1234;
  ring.minDiameterMm = 299.5;
  ring.maxDiameterMm = 301.0;
  ring.ovalityPct = 0.2934;
  ring.coveragePct = 97.25;
  // The missing-wall shares follow, in WallReason order.
  ring.wallSharePct = {97.25f, 0.0f, 1.5f, 0.25f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  std::string row;
  pipescan::report::appendProfileCsvRow(row, ring);
  CHECK(row ==
        "42,1400000000,12.346,-1.500,2.250,300.123,299.500,301.000,0.293,97.25,1,0.000,0"
        ",97.25,0.00,1.50,0.25,0.00,1.00,0.00,0.00,0.00,0.00\n");
  // Columns match the header.
  CHECK(std::count(row.begin(), row.end(), ',') ==
        std::count(pipescan::report::kProfilesCsvHeader.begin(),
                   pipescan::report::kProfilesCsvHeader.end(), ','));

  ring.valid = false;
  ring.coveragePct = 3.0;
  row.clear();
  pipescan::report::appendProfileCsvRow(row, ring);
  CHECK(row ==
        "42,1400000000,12.346,,,,,,,3.00,0,0.000,0"
        ",97.25,0.00,1.50,0.25,0.00,1.00,0.00,0.00,0.00,0.00\n");

  ring.valid = true;
  ring.ovalityPct = std::numeric_limits<double>::quiet_NaN();
  ring.centerMm.x() = -0.0001;  // rounds to zero: no "-0.000"
  row.clear();
  pipescan::report::appendProfileCsvRow(row, ring);
  CHECK(row ==
        "42,1400000000,12.346,0.000,2.250,300.123,299.500,301.000,,3.00,1,0.000,0"
        ",97.25,0.00,1.50,0.25,0.00,1.00,0.00,0.00,0.00,0.00\n");
}

TEST_CASE("profiles.csv's missing-wall columns name every reason in WallReason order",
          "[report][text]") {
  std::string expected;
  for (std::size_t k = 0; k < pipescan::profile::kWallReasonCount; ++k) {
    expected += std::string(",wall_") +
                pipescan::profile::wallReasonName(static_cast<pipescan::profile::WallReason>(k)) +
                "_pct";
  }
  CHECK(std::string(pipescan::report::kProfilesCsvHeader).ends_with(expected));
}

TEST_CASE("defects.csv has FORMAT.md's header and one row per defect", "[report][text]") {
  pipescan::map::Defect defect;
  defect.id = 1;
  defect.kind = pipescan::map::DefectKind::Protrusion;
  defect.startMm = 100.0;
  defect.endMm = 140.0;
  defect.clockFromDeg = 350.5;
  defect.clockToDeg = 7.0;
  defect.peakMm = -3.021;
  defect.areaMm2 = 1612.34;
  const std::string csv = pipescan::report::defectsCsv({defect});
  CHECK(csv ==
        "id,kind,start_mm,end_mm,clock_from_deg,clock_to_deg,peak_mm,area_mm2\n"
        "1,protrusion,100.00,140.00,350.50,7.00,-3.02,1612.3\n");
  CHECK(pipescan::report::defectsCsv({}) ==
        "id,kind,start_mm,end_mm,clock_from_deg,clock_to_deg,peak_mm,area_mm2\n");
}

TEST_CASE("summary.json parses, holds FORMAT.md's keys and nulls for unknowns", "[report][text]") {
  pipescan::report::RunSummary summary;
  summary.stats.source = "runs/pipe \"A\"\\east\n";
  summary.stats.frames = 1200;
  summary.stats.fps = 31.25;
  summary.validRings = 1180;
  summary.meanDiameterMm = 300.04;
  summary.maxOvalityPct = 0.8;
  summary.defects = 3;
  summary.complete = true;
  const auto json = JsonReader::parse(pipescan::report::summaryJson(summary));
  const auto& root = json.object();
  CHECK(root.at("frames").number() == 1200.0);
  CHECK(root.at("valid_rings").number() == 1180.0);
  CHECK(root.at("mean_diameter_mm").number() == Approx(300.04));
  CHECK(root.at("max_ovality_pct").number() == Approx(0.8));
  CHECK(root.at("defects").number() == 3.0);
  CHECK(root.at("fps").number() == Approx(31.25));
  CHECK(root.at("complete").boolean());
  CHECK(root.at("source").string() == summary.stats.source);
  CHECK(root.at("nominal_diameter_mm").isNull());
  CHECK(root.at("started_at").isNull());
  CHECK(root.at("segmentation").isObject());
  summary.stats.fps = std::numeric_limits<double>::infinity();
  CHECK(JsonReader::parse(pipescan::report::summaryJson(summary)).object().at("fps").isNull());
}
