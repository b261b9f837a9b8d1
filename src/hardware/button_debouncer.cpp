#include "pipescan/hardware/button_debouncer.h"

#include <cstdint>
#include <limits>

namespace pipescan::hardware {

ButtonDebouncer::ButtonDebouncer(int debounceMs, int longPressMs, bool initiallyPressed,
                                 std::int64_t startNs)
    : debounceNs_(static_cast<std::int64_t>(debounceMs) * 1'000'000),
      longPressNs_(static_cast<std::int64_t>(longPressMs) * 1'000'000),
      stable_(initiallyPressed),
      raw_(initiallyPressed),
      rawSinceNs_(startNs),
      pressStartNs_(startNs),
      longFired_(initiallyPressed) {}  // held at start: not a press of ours

void ButtonDebouncer::push(ButtonEvent::Kind kind, std::int64_t timestampNs) {
  if (count_ == static_cast<int>(queue_.size())) {  // nobody reads: keep the newest
    head_ = (head_ + 1) % static_cast<int>(queue_.size());
    --count_;
  }
  queue_[static_cast<std::size_t>((head_ + count_) % static_cast<int>(queue_.size()))] =
      ButtonEvent{kind, timestampNs};
  ++count_;
}

void ButtonDebouncer::advance(std::int64_t nowNs) {
  if (raw_ != stable_ && nowNs - rawSinceNs_ >= debounceNs_) {
    const std::int64_t at = rawSinceNs_ + debounceNs_;
    stable_ = raw_;
    if (stable_) {
      pressStartNs_ = rawSinceNs_;
      longFired_ = false;
      push(ButtonEvent::Kind::Pressed, at);
    } else {
      push(ButtonEvent::Kind::Released, at);
      if (!longFired_) push(ButtonEvent::Kind::ShortPress, at);
      longFired_ = true;
    }
  }
  if (stable_ && !longFired_ && nowNs - pressStartNs_ >= longPressNs_) {
    longFired_ = true;
    push(ButtonEvent::Kind::LongPress, pressStartNs_ + longPressNs_);
  }
}

void ButtonDebouncer::edge(bool pressed, std::int64_t timestampNs) {
  advance(timestampNs);  // what became stable before this edge counts first
  if (pressed == raw_) return;
  raw_ = pressed;
  rawSinceNs_ = timestampNs;
}

bool ButtonDebouncer::nextEvent(ButtonEvent& event) {
  if (count_ == 0) return false;
  event = queue_[static_cast<std::size_t>(head_)];
  head_ = (head_ + 1) % static_cast<int>(queue_.size());
  --count_;
  return true;
}

std::int64_t ButtonDebouncer::nextDeadlineNs() const {
  if (raw_ != stable_) return rawSinceNs_ + debounceNs_;
  if (stable_ && !longFired_) return pressStartNs_ + longPressNs_;
  return std::numeric_limits<std::int64_t>::max();
}

}  // namespace pipescan::hardware
