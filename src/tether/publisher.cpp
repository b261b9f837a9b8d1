#include "pipescan/tether/publisher.h"

#include <stdexcept>

namespace pipescan::tether {

Publisher::Publisher(const std::string& endpoint, int sendHighWaterMark)
    : context_(1), socket_(context_, zmq::socket_type::xpub) {
  socket_.set(zmq::sockopt::sndhwm, sendHighWaterMark);
  socket_.set(zmq::sockopt::xpub_nodrop, 1);
  // At exit, up to 1 s to deliver what is queued (the session's last status says "ended").
  socket_.set(zmq::sockopt::linger, 1000);
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error("tether: cannot bind the publisher to '" + endpoint +
                             "': " + error.what() +
                             " (is another pipescand running? change tether.endpoint)");
  }
  boundEndpoint_ = socket_.get(zmq::sockopt::last_endpoint);
}

bool Publisher::publish(std::string_view topic, std::string_view payload) {
  zmq::const_buffer topicBuffer(topic.data(), topic.size());
  const auto first =
      socket_.send(topicBuffer, zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  if (!first) {
    ++dropped_;
    return false;
  }
  zmq::const_buffer payloadBuffer(payload.data(), payload.size());
  // A multipart message is all or nothing: once the first part is queued the rest is too.
  socket_.send(payloadBuffer, zmq::send_flags::none);
  ++sent_;
  return true;
}

int Publisher::pollSubscriptions() {
  zmq::message_t message;
  while (socket_.recv(message, zmq::recv_flags::dontwait)) {
    if (message.size() == 0) continue;
    // XPUB reports each subscription as 0x01 + prefix and each unsubscription as 0x00 + prefix;
    // a subscriber is one whose prefix delivers rings: "ring" or a prefix of it, "" (every
    // topic) as pipescan station subscribes.
    const auto* bytes = static_cast<const char*>(message.data());
    const std::string_view prefix(bytes + 1, message.size() - 1);
    if (!std::string_view("ring").starts_with(prefix)) continue;
    subscribers_ += bytes[0] == 1 ? 1 : -1;
    if (subscribers_ < 0) subscribers_ = 0;
  }
  return subscribers_;
}

}  // namespace pipescan::tether
