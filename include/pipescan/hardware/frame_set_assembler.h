#pragma once

#include <array>
#include <cstdint>

namespace pipescan::hardware {

/// The streams a frame set is assembled from.
enum class Stream : int { Left = 0, Right = 1, Colour = 2 };
constexpr int kStreamCount = 3;

/// Why a frame left the assembler without becoming part of a set.
enum class DropReason : int {
  Unpaired = 0,   ///< No frame of another stream within the tolerance (its partner was lost,
                  ///< or came too late or too early).
  Overflow = 1,   ///< Waited longer than the queue holds: another stream stopped delivering.
  ClockJump = 2,  ///< Its stream's timestamps went backwards: older pending frames dropped.
};
constexpr int kDropReasonCount = 3;

/// Options, fixed at construction.
struct FrameSetAssemblerOptions {
  double pairToleranceMs = 2.0;  ///< Largest spread of timestamps within one set.
  bool colour = false;           ///< Sets need a colour frame too.
  int slotsPerStream = 4;        ///< Staging slots per stream (2..8): how far one stream may
                                 ///< run ahead of another before its oldest frames drop.
};

/// A set of matched frames: the staging slot of each stream (-1 for an unused stream).
struct AssembledSet {
  std::array<int, kStreamCount> slot{-1, -1, -1};
  std::int64_t timestampNs = 0;  ///< The left frame's timestamp (the rig frame is the left's).
};

/// Pairs the left, right (and colour) frames of one instant by their timestamps; pure and
/// deterministic. The caller stages each frame's pixels in a slot it gets from acquireSlot(),
/// commits the slot with the frame's timestamp, and takes a set when commit() says one is ready.
/// Matching: while every stream has a pending frame, the oldest pending frame of any stream that
/// is more than the tolerance older than the newest of the oldest frames is dropped (Unpaired);
/// when all oldest frames lie within the tolerance they form a set. So a frame is never paired
/// with one of another instant; a late frame waits (up to slotsPerStream - 1 frames) for its
/// partner; a frame whose partner never comes is dropped and counted, by reason and stream.
/// Timestamps must increase within a stream: one that does not (a camera restarted, a clock
/// jump) drops its stream's older pending frames (ClockJump).
/// No allocation. Thread-compatible (the capture thread owns it).
class FrameSetAssembler {
 public:
  /// `options` must be valid (tolerance > 0, 2 <= slotsPerStream <= 8).
  explicit FrameSetAssembler(const FrameSetAssemblerOptions& options);

  /// A free slot of `stream` for its next frame. When all are pending, the oldest pending frame
  /// is dropped (Overflow) and its slot returned.
  int acquireSlot(Stream stream);
  /// `slot` (from acquireSlot) now holds a frame taken at `timestampNs` (CLOCK_MONOTONIC).
  /// Returns true when a set is ready (takeSet). While one is ready, matching pauses.
  bool commit(Stream stream, int slot, std::int64_t timestampNs);
  /// Hands over the ready set; its slots become free on the next acquireSlot. False if none.
  bool takeSet(AssembledSet& set);
  /// Forgets every pending frame, uncounted (after a reconnect).
  void reset();

  bool uses(Stream stream) const;
  int pending(Stream stream) const;
  std::uint64_t setsAssembled() const { return setsAssembled_; }
  std::uint64_t dropped(DropReason reason) const { return dropped_[static_cast<int>(reason)]; }
  std::uint64_t droppedFrom(Stream stream) const { return droppedFrom_[static_cast<int>(stream)]; }
  std::uint64_t droppedTotal() const;
  const FrameSetAssemblerOptions& options() const { return options_; }

 private:
  static constexpr int kMaxSlots = 8;
  enum class SlotState : std::uint8_t { Free, Staging, Pending, InSet };
  struct Queue {
    std::array<SlotState, kMaxSlots> state{};
    std::array<std::int64_t, kMaxSlots> timestampNs{};
    std::array<int, kMaxSlots> order{};  // pending slots, oldest first
    int count = 0;
    bool hasLast = false;
    std::int64_t lastNs = 0;
  };
  void dropHead(int stream, DropReason reason);
  void match();

  FrameSetAssemblerOptions options_;
  std::int64_t toleranceNs_;
  std::array<Queue, kStreamCount> queues_{};
  bool ready_ = false;
  AssembledSet readySet_;
  bool handedOut_ = false;
  AssembledSet handedSet_;
  std::uint64_t setsAssembled_ = 0;
  std::array<std::uint64_t, kDropReasonCount> dropped_{};
  std::array<std::uint64_t, kStreamCount> droppedFrom_{};
};

}  // namespace pipescan::hardware
