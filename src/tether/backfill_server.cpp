#include "pipescan/tether/backfill_server.h"

#include <stdexcept>
#include <vector>

#include <zmq.hpp>

#include "pipescan/common/log.h"
#include "pipescan/wire/backfill.h"
#include "pipescan/wire/wire_error.h"
#include "poll_items.h"
#include "recording_index.h"

namespace pipescan::tether {

namespace {

// How often the index follows the recording while no request comes, so that answering a
// request needs little reading.
constexpr auto kRefreshInterval = std::chrono::milliseconds(500);

}  // namespace

struct BackfillServer::State {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::router};
  RecordingIndex index;
  State(const std::filesystem::path& directory, std::filesystem::file_time_type since)
      : index(directory, since) {}
};

BackfillServer::BackfillServer(BackfillServerOptions options)
    : options_(std::move(options)),
      state_(std::make_unique<State>(options_.recordingDirectory, options_.since)) {
  state_->socket.set(zmq::sockopt::linger, 0);
  // A request is one small frame: anything larger is not from a station.
  state_->socket.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(4096));
  // Replies are large: a station that stops reading loses its replies, never blocks us.
  state_->socket.set(zmq::sockopt::sndhwm, 16);
  state_->socket.set(zmq::sockopt::router_mandatory, 0);
  try {
    state_->socket.bind(options_.endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error("tether: cannot bind the backfill channel to '" + options_.endpoint +
                             "': " + error.what() + " (change tether.backfill_endpoint)");
  }
  boundEndpoint_ = state_->socket.get(zmq::sockopt::last_endpoint);
  thread_ = std::thread([this] { run(); });
}

BackfillServer::~BackfillServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

BackfillCounters BackfillServer::counters() const {
  return {.requests = requests_.load(),
          .refused = refused_.load(),
          .ringsServed = ringsServed_.load(),
          .ringsMissing = ringsMissing_.load()};
}

std::chrono::steady_clock::time_point BackfillServer::lastRequest() const {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(lastRequestNs_.load()));
}

void BackfillServer::run() {
  auto& socket = state_->socket;
  auto& index = state_->index;
  auto nextRefresh = std::chrono::steady_clock::now();
  while (!stop_) {
    if (std::chrono::steady_clock::now() >= nextRefresh) {
      index.refresh();
      nextRefresh = std::chrono::steady_clock::now() + kRefreshInterval;
    }
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    pollItems(&item, 1, std::chrono::milliseconds(50));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    zmq::message_t identity;
    zmq::message_t request;
    if (!socket.recv(identity, zmq::recv_flags::dontwait)) continue;
    const bool complete = socket.get(zmq::sockopt::rcvmore) &&
                          socket.recv(request, zmq::recv_flags::dontwait).has_value();
    while (socket.get(zmq::sockopt::rcvmore)) {  // one request a message: drop the rest
      zmq::message_t extra;
      if (!socket.recv(extra, zmq::recv_flags::dontwait)) break;
    }
    if (!complete) continue;
    lastRequestNs_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::steady_clock::now().time_since_epoch())
                         .count();

    wire::RingBackfillReply reply;
    std::vector<zmq::message_t> rings;
    try {
      const wire::RingBackfillRequest asked = wire::decodeBackfillRequest(
          std::string_view(static_cast<const char*>(request.data()), request.size()));
      reply.sessionId = asked.sessionId;
      reply.firstSequence = asked.firstSequence;
      reply.count = asked.count;
      // Rings published a moment ago may be in a chunk written since the last refresh.
      if (index.lastSequence(asked.sessionId) <
          static_cast<std::int64_t>(asked.firstSequence + asked.count - 1)) {
        index.refresh();
        nextRefresh = std::chrono::steady_clock::now() + kRefreshInterval;
      }
      std::size_t bytes = 0;
      index.fetch(asked.sessionId, asked.firstSequence, asked.count, [&](std::string_view ring) {
        if (bytes + ring.size() > options_.maxReplyBytes && !rings.empty()) return;
        bytes += ring.size();
        rings.emplace_back(ring.data(), ring.size());
      });
      reply.found = static_cast<std::uint32_t>(rings.size());
      reply.missing = asked.count - reply.found;
      if (reply.missing > 0) {
        const std::int64_t last = index.lastSequence(asked.sessionId);
        // Past the last ring indexed: not written through yet (or not published yet). Before
        // it: a hole in the recording (recorder stopped, damaged chunk), final.
        reply.retry = last < static_cast<std::int64_t>(asked.firstSequence + asked.count - 1) ||
                      bytes > options_.maxReplyBytes / 2;
        reply.problem = last < 0 ? "no ring of this session is in the recording (recorder off, "
                                   "another directory, or not written through yet)"
                        : reply.retry
                            ? "not all of them are in the recording yet; ask again"
                            : "the recording has no such rings (recorder stopped or damaged)";
      }
      ++requests_;
      ringsServed_ += reply.found;
      ringsMissing_ += reply.missing;
      PIPESCAN_LOG(Tether, Debug,
                   "backfill: session %016llx rings %llu+%u: %u served, %u missing%s%s",
                   static_cast<unsigned long long>(asked.sessionId),
                   static_cast<unsigned long long>(asked.firstSequence), asked.count, reply.found,
                   reply.missing, reply.problem.empty() ? "" : ": ", reply.problem.c_str());
    } catch (const wire::WireError& error) {
      ++refused_;
      reply = {};
      reply.count = 1;
      reply.missing = 1;
      reply.problem = std::string("request refused: ") + error.what();
      // The station is told; a misbehaving one must not flood the journal.
      PIPESCAN_LOG(Tether, Debug, "backfill: %s", reply.problem.c_str());
    }
    const std::string header = wire::encodeBackfillReply(reply);
    // A station gone since it asked makes these fail (router_mandatory off: dropped silently).
    if (!socket.send(identity, zmq::send_flags::sndmore | zmq::send_flags::dontwait)) continue;
    if (!socket.send(zmq::buffer(header),
                     (rings.empty() ? zmq::send_flags::none : zmq::send_flags::sndmore) |
                         zmq::send_flags::dontwait)) {
      continue;
    }
    for (std::size_t i = 0; i < rings.size(); ++i) {
      const auto more = i + 1 < rings.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
      if (!socket.send(rings[i], more | zmq::send_flags::dontwait)) break;
    }
  }
}

}  // namespace pipescan::tether
