#include "pipescan/tether/control_server.h"

#include <stdexcept>
#include <vector>

#include "poll_items.h"

namespace pipescan::tether {

ControlServer::ControlServer(const std::string& endpoint, Handler handler)
    : context_(1), socket_(context_, zmq::socket_type::rep), handler_(std::move(handler)) {
  socket_.set(zmq::sockopt::linger, 0);
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error("tether: cannot bind the control channel to '" + endpoint +
                             "': " + error.what() + " (change tether.control_endpoint)");
  }
  boundEndpoint_ = socket_.get(zmq::sockopt::last_endpoint);
}

bool ControlServer::poll(int timeoutMs, int extraFd) {
  std::vector<zmq::pollitem_t> items;
  items.push_back({socket_.handle(), 0, ZMQ_POLLIN, 0});
  if (extraFd >= 0) items.push_back({nullptr, extraFd, ZMQ_POLLIN, 0});
  pollItems(items.data(), items.size(), std::chrono::milliseconds(timeoutMs));
  if (items[0].revents & ZMQ_POLLIN) {
    zmq::message_t request;
    if (socket_.recv(request, zmq::recv_flags::dontwait)) {
      // Every further part of a multipart request is read and ignored: one request, one reply.
      while (socket_.get(zmq::sockopt::rcvmore)) {
        zmq::message_t extra;
        if (!socket_.recv(extra, zmq::recv_flags::dontwait)) break;
      }
      ++requests_;
      const std::string reply = handler_(request.to_string());
      socket_.send(zmq::buffer(reply), zmq::send_flags::none);
    }
  }
  return extraFd >= 0 && (items[1].revents & ZMQ_POLLIN);
}

}  // namespace pipescan::tether
