#pragma once

#include <functional>
#include <string>

#include <zmq.hpp>

namespace pipescan::tether {

/// The daemon's control channel: a ZeroMQ REP socket answering one reply per request. The
/// handler gets the request's bytes and returns the reply's (wire::ControlRequest/Reply; it
/// validates them). Bound to one thread (the daemon's main thread, which polls it).
class ControlServer {
 public:
  using Handler = std::function<std::string(const std::string& request)>;

  /// Binds `endpoint`. Throws std::runtime_error naming it when it cannot be bound.
  ControlServer(const std::string& endpoint, Handler handler);

  /// Waits up to `timeoutMs` for a request (and for `extraFd` to become readable, when >= 0:
  /// e.g. a signalfd, so one wait serves both); answers at most one request. Returns true when
  /// `extraFd` is readable.
  bool poll(int timeoutMs, int extraFd = -1);

  std::uint64_t requests() const { return requests_; }
  const std::string& boundEndpoint() const { return boundEndpoint_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  Handler handler_;
  std::string boundEndpoint_;
  std::uint64_t requests_ = 0;
};

}  // namespace pipescan::tether
