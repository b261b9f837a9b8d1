#include "pipescan/service/stage_supervisor.h"

#include <cstdio>
#include <stdexcept>

namespace pipescan::service {

namespace {

std::string stallMessage(const std::string& stage, std::chrono::nanoseconds stalledFor,
                         std::uint32_t waiting) {
  char numbers[96];
  std::snprintf(numbers, sizeof numbers, "%.1f s with %u %s waiting",
                std::chrono::duration<double>(stalledFor).count(), waiting,
                waiting == 1 ? "item" : "items");
  return "stage '" + stage + "' made no progress for " + numbers;
}

}  // namespace

std::string SupervisorVerdict::describe() const {
  std::string text;
  for (const StageStall& stall : stalled) {
    if (!text.empty()) text += "; ";
    text += stall.message;
  }
  return text;
}

StageSupervisor::StageSupervisor(Options options) : options_(options) {
  if (options_.stallTimeout <= std::chrono::nanoseconds::zero()) {
    throw std::invalid_argument("StageSupervisor: stallTimeout must be positive");
  }
}

StageSupervisor::Stage& StageSupervisor::addStage(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("StageSupervisor: a stage needs a name");
  for (const auto& stage : stages_) {
    if (stage->name == name) {
      throw std::invalid_argument("StageSupervisor: stage '" + name + "' is registered twice");
    }
  }
  stages_.push_back(std::make_unique<Stage>());
  stages_.back()->name = name;
  return *stages_.back();
}

StageHeartbeat& StageSupervisor::registerStage(const std::string& name) {
  Stage& stage = addStage(name);
  stage.heartbeat = &stage.ownHeartbeat;
  return stage.ownHeartbeat;
}

void StageSupervisor::watchStage(const std::string& name, const StageHeartbeat& heartbeat) {
  addStage(name).heartbeat = &heartbeat;
}

SupervisorVerdict StageSupervisor::check(Clock::time_point now) {
  SupervisorVerdict verdict;
  for (const auto& stage : stages_) {
    const StageProgress progress = stage->heartbeat->read();
    // Idle, progressing or seen for the first time: the stall timer restarts now. Timing from
    // the last check that saw the stage idle (work appeared after it), not from its last item
    // (possibly long before an idle spell), is what makes a long idle period harmless.
    if (!stage->lastProgressAt || progress.waiting == 0 ||
        progress.processed != stage->lastProcessed) {
      stage->lastProcessed = progress.processed;
      stage->lastProgressAt = now;
      continue;
    }
    const auto stalledFor = now - *stage->lastProgressAt;
    if (stalledFor >= options_.stallTimeout) {
      verdict.stalled.push_back({stage->name, stalledFor, progress.waiting, progress.processed,
                                 stallMessage(stage->name, stalledFor, progress.waiting)});
    }
  }
  return verdict;
}

std::vector<std::string> StageSupervisor::stageNames() const {
  std::vector<std::string> names;
  names.reserve(stages_.size());
  for (const auto& stage : stages_) names.push_back(stage->name);
  return names;
}

}  // namespace pipescan::service
