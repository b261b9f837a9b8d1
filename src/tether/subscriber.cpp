#include "pipescan/tether/subscriber.h"

#include <stdexcept>

#include "poll_items.h"

namespace pipescan::tether {

Subscriber::Subscriber(const std::string& endpoint, int receiveHighWaterMark)
    : context_(1), socket_(context_, zmq::socket_type::sub) {
  socket_.set(zmq::sockopt::rcvhwm, receiveHighWaterMark);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::reconnect_ivl, 100);
  socket_.set(zmq::sockopt::reconnect_ivl_max, 2000);
  socket_.set(zmq::sockopt::subscribe, "");
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error("tether: cannot connect to '" + endpoint + "': " + error.what() +
                             " (expected e.g. tcp://robot:5560)");
  }
}

bool Subscriber::receive(TetherMessage& message, std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  pollItems(&item, 1, timeout);
  if (!(item.revents & ZMQ_POLLIN)) return false;
  zmq::message_t topic;
  if (!socket_.recv(topic, zmq::recv_flags::dontwait)) return false;
  message.topic = topic.to_string();
  if (!socket_.get(zmq::sockopt::rcvmore)) {
    message.payload.rebuild(0);
    return true;
  }
  // A multipart message arrives whole: once its first part is here, so are the others.
  if (!socket_.recv(message.payload, zmq::recv_flags::dontwait)) return false;
  while (socket_.get(zmq::sockopt::rcvmore)) {
    zmq::message_t extra;
    if (!socket_.recv(extra, zmq::recv_flags::dontwait)) break;
  }
  return true;
}

bool requestControl(const std::string& endpoint, const std::string& request, std::string& reply,
                    std::chrono::milliseconds timeout, std::string& error) {
  zmq::context_t context(1);
  zmq::socket_t socket(context, zmq::socket_type::req);
  socket.set(zmq::sockopt::linger, 0);
  try {
    socket.connect(endpoint);
  } catch (const zmq::error_t& failure) {
    error = "cannot connect to '" + endpoint + "': " + failure.what();
    return false;
  }
  socket.send(zmq::buffer(request), zmq::send_flags::none);
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  pollItems(&item, 1, timeout);
  if (!(item.revents & ZMQ_POLLIN)) {
    error = "no reply from '" + endpoint + "' within " + std::to_string(timeout.count()) +
            " ms (is pipescand running? is tether.control_endpoint right?)";
    return false;
  }
  zmq::message_t message;
  if (!socket.recv(message, zmq::recv_flags::none)) {
    error = "reply from '" + endpoint + "' could not be read";
    return false;
  }
  reply = message.to_string();
  return true;
}

}  // namespace pipescan::tether
