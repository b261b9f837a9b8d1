#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "pipescan/wire/backfill.h"

namespace pipescan::tether {

/// The station's end of the backfill channel (docs/wire.md "Backfill"): a DEALER socket
/// connected to the daemon's BackfillServer. Requests and replies are not lock-stepped: a
/// request whose reply never comes (daemon restarted, link down) is simply asked again, and a
/// late reply to an old request is still good data. Bound to one thread.
class BackfillClient {
 public:
  /// `endpoint`: e.g. "tcp://robot:5562". Throws std::runtime_error naming it when malformed.
  explicit BackfillClient(const std::string& endpoint);

  /// Sends a request without waiting; false when it could not be queued (not connected).
  bool request(const wire::RingBackfillRequest& request);
  /// The next reply if one has arrived (no waiting): its header and its ring payloads. Throws
  /// wire::WireError when the header does not decode (the rings are dropped with it).
  bool receive(wire::RingBackfillReply& reply, std::vector<zmq::message_t>& rings);
  /// For zmq::poll together with other sockets.
  void* socketHandle() { return socket_.handle(); }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
};

}  // namespace pipescan::tether
