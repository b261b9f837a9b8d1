#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <zmq.hpp>

namespace pipescan::tether {

/// The robot's end of the tether: a ZeroMQ publisher of [topic][payload] messages
/// (docs/wire.md). An XPUB socket with XPUB_NODROP, so that a subscriber whose queue is full
/// (send high-water mark) makes send() refuse the message at once instead of ZeroMQ dropping
/// it silently: the publisher counts it and never waits. With no subscriber, messages go
/// nowhere and count as unsent, not dropped. Bound to one thread (the publish thread).
class Publisher {
 public:
  /// Binds `endpoint` (e.g. "tcp://*:5560"). Throws std::runtime_error naming the endpoint
  /// and what to do when it cannot be bound (address in use, bad address).
  Publisher(const std::string& endpoint, int sendHighWaterMark);

  /// Sends one message without blocking; false when a subscriber's queue was full (counted).
  bool publish(std::string_view topic, std::string_view payload);
  /// Reads subscription changes (call periodically); returns the subscribers known now.
  int pollSubscriptions();

  int subscribers() const { return subscribers_; }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t dropped() const { return dropped_; }
  /// The endpoint actually bound (with the port chosen when the config asked for port 0 / *).
  const std::string& boundEndpoint() const { return boundEndpoint_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string boundEndpoint_;
  int subscribers_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace pipescan::tether
