#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include <zmq.hpp>

namespace pipescan::tether {

/// One message from the tether.
struct TetherMessage {
  std::string topic;
  zmq::message_t payload;
  std::string_view payloadView() const {
    return {static_cast<const char*>(payload.data()), payload.size()};
  }
};

/// The surface station's end of the tether: a SUB socket connected to the daemon's publisher,
/// subscribed to every topic. ZeroMQ reconnects by itself after a tether drop or a daemon
/// restart; the station sees that as a silence (no status for a while) and as a new session id
/// or a sequence gap in what follows. Bound to one thread.
class Subscriber {
 public:
  /// `endpoint`: e.g. "tcp://robot:5560". Throws std::runtime_error naming it when malformed.
  Subscriber(const std::string& endpoint, int receiveHighWaterMark = 10000);

  /// The next message, waiting at most `timeout`; false when none came.
  bool receive(TetherMessage& message, std::chrono::milliseconds timeout);
  /// For zmq::poll together with other sockets (then receive with a zero timeout).
  void* socketHandle() { return socket_.handle(); }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
};

/// A one-shot control client: sends a request to the daemon's REP socket and waits for the
/// reply. Returns false (and `error`) on timeout or failure; a fresh socket per call, so a lost
/// reply never wedges the REQ state machine.
bool requestControl(const std::string& endpoint, const std::string& request, std::string& reply,
                    std::chrono::milliseconds timeout, std::string& error);

}  // namespace pipescan::tether
