#include "pipescan/pipeline/stage_table.h"

namespace pipescan::pipeline {

std::optional<StageId> findStage(std::string_view name) {
  for (const StageInfo& stage : kStages) {
    if (name == stage.name) return stage.id;
  }
  return std::nullopt;
}

std::vector<std::string> stageNames() {
  std::vector<std::string> names;
  names.reserve(kStages.size());
  for (const StageInfo& stage : kStages) names.emplace_back(stage.name);
  return names;
}

}  // namespace pipescan::pipeline
