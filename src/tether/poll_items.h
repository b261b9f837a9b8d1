#pragma once

#include <cerrno>
#include <chrono>
#include <cstddef>

#include <zmq.hpp>

namespace pipescan::tether {

/// zmq::poll for the tether's sockets, with a signal that interrupts the wait (EINTR: e.g.
/// Ctrl-C with a handler installed, or SIGWINCH, SIGCHLD) taken as "nothing arrived": cppzmq
/// throws zmq::error_t for it, which would otherwise tear a caller's loop down before it can
/// finish its work. Every other error still throws. Returns the number of items with events.
inline std::size_t pollItems(zmq::pollitem_t* items, std::size_t count,
                             std::chrono::milliseconds timeout) {
  try {
    return static_cast<std::size_t>(zmq::poll(items, count, timeout));
  } catch (const zmq::error_t& error) {
    if (error.num() != EINTR) throw;
    for (std::size_t i = 0; i < count; ++i) items[i].revents = 0;
    return 0;
  }
}

}  // namespace pipescan::tether
