#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/report/scan_output.h"
#include "report/json_reader.h"
#include "report/ply_reader.h"
#include "report/scan_run.h"
#include "support/temp_dir.h"

using pipescan::report::RunStats;
using pipescan::report::ScanOutput;
using pipescan::report::ScanOutputOptions;
using pipescan::testing::JsonReader;

namespace {

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::string text(static_cast<std::size_t>(std::filesystem::file_size(path)), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  REQUIRE(in);
  return text;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) out.push_back(line);
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

RunStats stats(std::int64_t frames) {
  RunStats s;
  s.source = "synthetic <paper> run";
  s.frames = frames;
  s.fps = 29.5;
  s.wallTimeS = 14.2;
  s.startedAt = "2024-05-01T09:30:00Z";
  return s;
}

// Files in `dir` other than the OUT files: scratch and temporaries.
std::vector<std::string> leftovers(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".tmp") || name.starts_with(".pipescan-")) names.push_back(name);
  }
  return names;
}

}  // namespace

TEST_CASE("the OUT directory holds every file, per FORMAT.md", "[report][out]") {
  pipescan::testing::TempDir dir("pipescan-out");
  const auto out = dir.path() / "OUT";
  ScanOutputOptions options;
  options.nominalDiameterMm = 300.0;
  std::mt19937 random(17);
  {
    ScanOutput output(out, options);
    pipescan::testing::addRun(output, pipescan::testing::paperPipe(), 0.0, 419.0, random);
    output.finish(stats(420));
    CHECK(output.finished());
  }
  CHECK(leftovers(out).empty());

  // profiles.csv: the exact header, one row per frame, lost frames with valid = 0.
  const auto profiles = lines(readText(out / "profiles.csv"));
  REQUIRE(profiles.size() == 421);
  CHECK(profiles[0] ==
        "frame,t_ns,distance_mm,center_x_mm,center_y_mm,diameter_mm,min_diameter_mm,"
        "max_diameter_mm,ovality_pct,coverage_pct,valid,encoder_distance_mm,slip,"
        "wall_measured_pct,wall_laser_off_pct,wall_too_faint_pct,wall_occluded_pct,"
        "wall_reflection_pct,wall_water_pct,wall_disagreement_pct,wall_out_of_view_pct,"
        "wall_outlier_pct,wall_no_depth_pct");
  CHECK(profiles[1].starts_with("0,0,0.000,4.000,-3.000,"));
  // The emulated circle fit's diameter: 300 mm within the noise of a median of 720 points.
  CHECK(std::stod(profiles[1].substr(std::string("0,0,0.000,4.000,-3.000,").size())) ==
        Approx(300.0).margin(0.05));
  // valid; no encoder distance, no slip; these emulated rings carry no wall shares
  CHECK(profiles[1].ends_with(",1,0.000,0,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0.00"));
  CHECK(profiles[50] ==
        "49,1633333317,49.000,,,,,,,4.00,0,0.000,0,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0.00,0."
        "00");

  // defects.csv: the exact header and the three defects, by distance.
  const auto defects = lines(readText(out / "defects.csv"));
  REQUIRE(defects.size() == 4);
  CHECK(defects[0] == "id,kind,start_mm,end_mm,clock_from_deg,clock_to_deg,peak_mm,area_mm2");
  CHECK(defects[1].starts_with("1,protrusion,"));
  CHECK(defects[2].starts_with("2,protrusion,"));
  CHECK(defects[3].starts_with("3,cavity,"));

  // summary.json: FORMAT.md's keys with the run's figures.
  const auto summary = JsonReader::parse(readText(out / "summary.json"));
  const auto& root = summary.object();
  CHECK(root.at("frames").number() == 420.0);
  CHECK(root.at("valid_rings").number() == 420.0 - 8.0);
  CHECK(root.at("mean_diameter_mm").number() == Approx(300.0));
  CHECK(root.at("max_ovality_pct").number() == Approx(0.0));
  CHECK(root.at("defects").number() == 3.0);
  CHECK(root.at("fps").number() == Approx(29.5));
  CHECK(root.at("complete").boolean());
  CHECK(root.at("cavities").number() == 1.0);
  CHECK(root.at("protrusions").number() == 2.0);
  CHECK(root.at("largest_protrusion_mm").number() == Approx(-10.0).margin(0.5));
  CHECK(root.at("length_mm").number() == Approx(419.0));
  REQUIRE(root.at("max_capacity_loss_pct").isNumber());
  // The 10 mm plate over 50 mm of arc takes ~500 mm^2 of the 70686 mm^2 section: ~0.7 %.
  CHECK(root.at("max_capacity_loss_pct").number() == Approx(100.0 * 500.0 / 70686.0).margin(0.2));

  // map.ply opens in a strict reader and matches the summary's counts.
  const auto mesh = pipescan::testing::readPly((out / "map.ply").string());
  CHECK(static_cast<double>(mesh.vertices.size()) == root.at("map_vertices").number());
  CHECK(static_cast<double>(mesh.faces.size()) == root.at("map_faces").number());
  CHECK(mesh.vertices.size() > 400u * 700u);

  // The pictures decode.
  for (const char* name : {"heatmap.png", "texture.png", "profile.png"}) {
    const cv::Mat image = cv::imread((out / name).string(), cv::IMREAD_COLOR);
    INFO(name);
    CHECK(image.cols > 600);
    CHECK(image.rows > 400);
  }

  // report.html: self-contained, the three pictures inline, the defect table.
  const std::string html = readText(out / "report.html");
  CHECK(html.starts_with("<!DOCTYPE html>"));
  CHECK(count(html, "src=\"data:image/png;base64,") == 3);
  CHECK(count(html, "http://") == 0);
  CHECK(count(html, "https://") == 0);
  CHECK(count(html, "<script") == 0);
  CHECK(count(html, "class=\"protrusion\">protrusion") == 2);
  CHECK(count(html, "class=\"cavity\">cavity") == 1);
  CHECK(count(html, "synthetic &lt;paper&gt; run") >= 1);  // the source, escaped
  CHECK(count(html, "complete run") == 1);
}

TEST_CASE("snapshots write every file from the rings so far and the run goes on", "[report][out]") {
  pipescan::testing::TempDir dir("pipescan-out");
  std::mt19937 random(18);
  ScanOutput output(dir.path(), ScanOutputOptions{});
  pipescan::testing::addRun(output, pipescan::testing::paperPipe(), 0.0, 229.0, random, 360);
  output.writeSnapshot(stats(0));
  {
    const auto root = JsonReader::parse(readText(dir / "summary.json"));
    CHECK_FALSE(root.object().at("complete").boolean());
    CHECK(root.object().at("frames").number() == 230.0);  // 0: the rings added
    CHECK(root.object().at("defects").number() == 2.0);   // the second one still open
    CHECK(lines(readText(dir / "profiles.csv")).size() == 231);
    CHECK(count(readText(dir / "report.html"), "snapshot of a run in progress") == 1);
    pipescan::testing::readPly((dir / "map.ply").string());  // complete and valid
  }
  // A snapshot without the mesh leaves map.ply alone (it is the costly file on long runs).
  std::filesystem::remove(dir / "map.ply");
  output.writeSnapshot(stats(0), ScanOutput::MapSnapshot::Skip);
  CHECK_FALSE(std::filesystem::exists(dir / "map.ply"));
  CHECK(std::filesystem::exists(dir / "summary.json"));
  pipescan::testing::addRun(output, pipescan::testing::paperPipe(), 230.0, 419.0, random, 360);
  output.finish(stats(420));
  pipescan::testing::readPly((dir / "map.ply").string());
  const auto root = JsonReader::parse(readText(dir / "summary.json"));
  CHECK(root.object().at("complete").boolean());
  CHECK(root.object().at("defects").number() == 3.0);
  CHECK(lines(readText(dir / "profiles.csv")).size() == 421);
  // After finish() more rings and snapshots change nothing.
  pipescan::testing::addRun(output, pipescan::testing::paperPipe(), 420.0, 430.0, random, 360);
  output.writeSnapshot(stats(999));
  CHECK(lines(readText(dir / "profiles.csv")).size() == 421);
}

TEST_CASE("an OUT directory with results is not overwritten by accident", "[report][out]") {
  pipescan::testing::TempDir dir("pipescan-out");
  {
    ScanOutput output(dir.path(), ScanOutputOptions{});
    output.finish(stats(0));
  }
  CHECK_THROWS_AS(ScanOutput(dir.path(), ScanOutputOptions{}), pipescan::InputError);
  ScanOutputOptions overwrite;
  overwrite.overwrite = true;
  ScanOutput again(dir.path(), overwrite);
  CHECK_FALSE(std::filesystem::exists(dir / "summary.json"));  // the old results are gone
  again.finish(stats(0));
  // A run without a single valid ring still gives every file.
  const auto root = JsonReader::parse(readText(dir / "summary.json"));
  CHECK(root.object().at("valid_rings").number() == 0.0);
  CHECK(root.object().at("mean_diameter_mm").isNull());
  CHECK(std::filesystem::exists(dir / "heatmap.png"));
}

TEST_CASE("the writer's memory does not grow with the number of rings", "[report][out][memory]") {
  pipescan::testing::TempDir dir("pipescan-out");
  std::mt19937 random(19);
  ScanOutput output(dir.path(), ScanOutputOptions{});
  pipescan::testing::SyntheticPipe pipe;
  pipescan::testing::addRun(output, pipe, 0.0, 499.0, random, 180);
  const std::size_t early = output.memoryBytes();
  pipescan::testing::addRun(output, pipe, 500.0, 2999.0, random, 180);
  CHECK(output.memoryBytes() == early);
  output.finish(stats(3000));
  // The mesh went to disk: 3000 rings of 180 points (less the lost frames' rings).
  CHECK(output.lastSummary().mapVertices == (3000 - 60) * 180);
}
