#include "pipescan/service/stall_injector.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "pipescan/common/input_error.h"

namespace pipescan::service {

namespace {

bool isStageCharacter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

[[noreturn]] void throwMalformed(std::string_view text, std::string_view source,
                                 const std::string& problem) {
  throw InputError(std::string(source) + "='" + std::string(text) + "': " + problem +
                   "; expected STAGE@SECONDS, e.g. fusion@2.0 (the fusion stage stalls 2 s "
                   "after start), or unset it to inject nothing");
}

}  // namespace

StallFault parseStallFault(std::string_view text, std::string_view source) {
  const auto at = text.find('@');
  if (at == std::string_view::npos) throwMalformed(text, source, "no '@'");
  const std::string_view stage = text.substr(0, at);
  const std::string_view seconds = text.substr(at + 1);
  if (stage.empty()) throwMalformed(text, source, "no stage name before '@'");
  for (const char c : stage) {
    if (!isStageCharacter(c)) {
      throwMalformed(
          text, source,
          "stage names use letters, digits, '_' and '-' only, not '" + std::string(1, c) + "'");
    }
  }
  double delayS = 0.0;
  const auto [end, error] =
      std::from_chars(seconds.data(), seconds.data() + seconds.size(), delayS);
  if (seconds.empty() || error != std::errc() || end != seconds.data() + seconds.size() ||
      !std::isfinite(delayS) || delayS < 0.0 || delayS > 1e6) {
    throwMalformed(text, source,
                   "'" + std::string(seconds) + "' is not a number of seconds from 0 to 1e6");
  }
  return {std::string(stage), std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::duration<double>(delayS))};
}

void StallInjector::arm(StallFault fault, Clock::time_point armedAt) {
  deadline_ = armedAt + fault.after;
  fault_ = std::move(fault);
  armed_.store(true, std::memory_order_release);
}

bool StallInjector::armFromEnvironment(Clock::time_point armedAt) {
  const char* value = std::getenv(kEnvironmentVariable);
  if (value == nullptr || value[0] == '\0') return false;
  variableText_ = value;
  arm(parseStallFault(variableText_, kEnvironmentVariable), armedAt);
  return true;
}

void StallInjector::validateStage(const std::vector<std::string>& stageNames) const {
  if (!fault_) return;
  std::string known;
  for (const std::string& name : stageNames) {
    if (name == fault_->stage) return;
    known += (known.empty() ? "" : ", ") + name;
  }
  const std::string source = variableText_.empty()
                                 ? std::string("stall fault")
                                 : std::string(kEnvironmentVariable) + "='" + variableText_ + "'";
  throw InputError(source + ": there is no stage '" + fault_->stage + "'; the stages are " +
                   (known.empty() ? std::string("(none)") : known));
}

bool StallInjector::maybeStall(std::string_view stage) {
  if (!armed_.load(std::memory_order_acquire)) return false;
  if (stage != fault_->stage || Clock::now() < deadline_) return false;
  std::unique_lock lock(mutex_);
  if (released_) return false;
  ++stalled_;
  wake_.wait(lock, [this] { return released_; });
  --stalled_;
  return true;
}

void StallInjector::release() {
  {
    std::lock_guard lock(mutex_);
    released_ = true;
  }
  armed_.store(false, std::memory_order_release);
  wake_.notify_all();
}

int StallInjector::stalledThreads() const {
  std::lock_guard lock(mutex_);
  return stalled_;
}

}  // namespace pipescan::service
