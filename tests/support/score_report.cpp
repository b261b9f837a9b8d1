// pipescan-score: the scan core's accuracy on simulated runs against their ground truth, one
// line per seed and the medians with ranges, for tuning and closing notes (the tests assert
// the bars; this prints the figures).
//
//   pipescan-score SCENARIO [--seeds 1,2,3] [--frames N] [--step S] [--rays R] [--settle-mm D]
//                  [--defects] [--params FILE]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "pipescan/sim/scenario.h"
#include "scenario_score.h"

using namespace pipescan;

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::puts(
        "usage: pipescan-score SCENARIO [--seeds 1,2,3] [--frames N] [--step S] [--rays R]\n"
        "                      [--settle-mm D] [--defects] [--params FILE]");
    return argc < 2 ? 2 : 0;
  }
  try {
    const std::string scenario = argv[1];
    std::vector<std::uint64_t> seeds{1};
    testing::ScoreOptions options;
    std::string paramsFile;
    for (int i = 2; i < argc; ++i) {
      const std::string key = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error(key + " needs a value");
        return argv[++i];
      };
      if (key == "--seeds") {
        seeds.clear();
        std::stringstream list(value());
        for (std::string item; std::getline(list, item, ',');) seeds.push_back(std::stoull(item));
      } else if (key == "--frames") {
        options.frames = std::stoi(value());
      } else if (key == "--step") {
        options.step = std::stoi(value());
      } else if (key == "--rays") {
        options.rays = std::stoi(value());
      } else if (key == "--settle-mm") {
        options.settleMm = std::stod(value());
      } else if (key == "--defects") {
        options.defects = true;
      } else if (key == "--params") {
        paramsFile = value();
      } else {
        throw std::runtime_error("unknown option " + key + " (see --help)");
      }
    }
    std::vector<double> diameter, points, coverage, distance, falseDefects, peak;
    for (const std::uint64_t seed : seeds) {
      sim::ScenarioParams params = sim::makeScenario(scenario);
      if (!paramsFile.empty()) sim::applyScenarioFile(params, paramsFile);
      params.seed = seed;
      const testing::ScenarioScore score = testing::scoreScenario(params, options);
      std::printf("%s seed %llu: %s\n", scenario.c_str(), static_cast<unsigned long long>(seed),
                  score.summary().c_str());
      for (const testing::DefectScore& d : score.defects) {
        std::printf("  defect %d: true %+.2f mm at %.0f-%.0f mm, %.0f deg: %s %+.2f mm at %.0f\n",
                    d.trueIndex, d.truePeakMm, d.trueStartMm, d.trueEndMm, d.trueClockDeg,
                    d.detected ? "reported" : "MISSED", d.reportedPeakMm, d.reportedStartMm);
      }
      std::fflush(stdout);
      diameter.push_back(score.diameterRmseMm);
      points.push_back(score.pointRmseMm);
      coverage.push_back(score.coverageMedianPct);
      distance.push_back(score.finalDistanceErrorMm);
      falseDefects.push_back(score.falseDefects);
    }
    std::printf(
        "%s over %zu seeds: diameter RMSE %s mm, point RMSE %s mm, coverage %s %%, final "
        "distance error %s mm, false defects %s\n",
        scenario.c_str(), seeds.size(), testing::medianRange(diameter).c_str(),
        testing::medianRange(points).c_str(), testing::medianRange(coverage, 1).c_str(),
        testing::medianRange(distance, 1).c_str(), testing::medianRange(falseDefects, 0).c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "pipescan-score: %s\n", error.what());
    return 1;
  }
  return 0;
}
