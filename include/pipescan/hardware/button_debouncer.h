#pragma once

#include <array>
#include <cstdint>

namespace pipescan::hardware {

/// What the debounced button did.
struct ButtonEvent {
  enum class Kind {
    Pressed,     ///< Held down for debounceMs.
    Released,    ///< Let go (stable for debounceMs).
    ShortPress,  ///< Released before longPressMs: with Released.
    LongPress,   ///< Still held longPressMs after the press began: once per press.
  };
  Kind kind = Kind::Pressed;
  std::int64_t timestampNs = 0;  ///< When it became true (press start + debounce, ...).
};

/// Debounces a push button from its raw edges (logical level: true = pressed). A level counts
/// once it has been stable for debounceMs; bounce shorter than that is ignored. A press is
/// "long" when the button is still held longPressMs after it went down (reported while held,
/// so the user gets the action without releasing); a press released earlier is "short"
/// (reported on release, so that a long press never also counts as a short one).
/// Pure: time comes from the event timestamps and advance(now). No allocation. Thread-compatible.
class ButtonDebouncer {
 public:
  ButtonDebouncer(int debounceMs, int longPressMs, bool initiallyPressed = false,
                  std::int64_t startNs = 0);

  /// The raw line changed to `pressed` at `timestampNs` (kernel event time).
  void edge(bool pressed, std::int64_t timestampNs);
  /// Time passed to `nowNs` without an edge: commits levels that have become stable and fires
  /// the long press.
  void advance(std::int64_t nowNs);
  /// Takes the oldest pending event; false when none.
  bool nextEvent(ButtonEvent& event);
  /// When advance() should next be called to report something on time (INT64_MAX: nothing
  /// pending).
  std::int64_t nextDeadlineNs() const;
  bool pressed() const { return stable_; }

 private:
  void push(ButtonEvent::Kind kind, std::int64_t timestampNs);
  std::int64_t debounceNs_;
  std::int64_t longPressNs_;
  bool stable_;
  bool raw_;
  std::int64_t rawSinceNs_;
  std::int64_t pressStartNs_ = 0;
  bool longFired_ = false;
  std::array<ButtonEvent, 8> queue_{};
  int head_ = 0, count_ = 0;
};

}  // namespace pipescan::hardware
