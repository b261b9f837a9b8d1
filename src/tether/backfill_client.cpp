#include "pipescan/tether/backfill_client.h"

#include <stdexcept>

namespace pipescan::tether {

BackfillClient::BackfillClient(const std::string& endpoint)
    : context_(1), socket_(context_, zmq::socket_type::dealer) {
  socket_.set(zmq::sockopt::linger, 0);
  // Queue requests only on a live connection: one asked while the link is down is asked again
  // later anyway, and would otherwise pile up.
  socket_.set(zmq::sockopt::immediate, 1);
  socket_.set(zmq::sockopt::sndhwm, 4);
  socket_.set(zmq::sockopt::reconnect_ivl, 100);
  socket_.set(zmq::sockopt::reconnect_ivl_max, 2000);
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error("tether: cannot connect the backfill channel to '" + endpoint +
                             "': " + error.what() + " (expected e.g. tcp://robot:5562)");
  }
}

bool BackfillClient::request(const wire::RingBackfillRequest& request) {
  const std::string payload = wire::encodeBackfillRequest(request);
  try {
    return socket_.send(zmq::buffer(payload), zmq::send_flags::dontwait).has_value();
  } catch (const zmq::error_t& error) {
    if (error.num() == EINTR) return false;
    throw;
  }
}

bool BackfillClient::receive(wire::RingBackfillReply& reply, std::vector<zmq::message_t>& rings) {
  rings.clear();
  zmq::message_t header;
  if (!socket_.recv(header, zmq::recv_flags::dontwait)) return false;
  // A multipart message arrives whole: the rings are here with the header.
  while (socket_.get(zmq::sockopt::rcvmore)) {
    zmq::message_t ring;
    if (!socket_.recv(ring, zmq::recv_flags::dontwait)) break;
    rings.push_back(std::move(ring));
  }
  reply = wire::decodeBackfillReply(
      std::string_view(static_cast<const char*>(header.data()), header.size()));
  return true;
}

}  // namespace pipescan::tether
