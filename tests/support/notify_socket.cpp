#include "support/notify_socket.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace pipescan::testing {

namespace {

[[noreturn]] void throwErrno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parseNotifyFields(std::string_view text) {
  std::vector<std::pair<std::string, std::string>> fields;
  while (!text.empty()) {
    const auto end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    const auto equals = line.find('=');
    if (equals != std::string_view::npos) {
      fields.emplace_back(std::string(line.substr(0, equals)),
                          std::string(line.substr(equals + 1)));
    }
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return fields;
}

std::optional<std::string> NotifyMessage::value(std::string_view key) const {
  std::optional<std::string> found;
  for (const auto& [fieldKey, fieldValue] : fields) {
    if (fieldKey == key) found = fieldValue;
  }
  return found;
}

bool NotifyMessage::has(std::string_view key, std::string_view expected) const {
  for (const auto& [fieldKey, fieldValue] : fields) {
    if (fieldKey == key && fieldValue == expected) return true;
  }
  return false;
}

NotifySocket::NotifySocket() {
  path_ = (directory_.path() / "notify").string();
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path_.size() >= sizeof address.sun_path) {
    throw std::system_error(ENAMETOOLONG, std::generic_category(), "notify socket path " + path_);
  }
  std::memcpy(address.sun_path, path_.c_str(), path_.size() + 1);

  socket_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (socket_ < 0) throwErrno("socket(AF_UNIX, SOCK_DGRAM)");
  const int on = 1;
  if (::setsockopt(socket_, SOL_SOCKET, SO_PASSCRED, &on, sizeof on) != 0 ||
      ::bind(socket_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 ||
      ::pipe2(stopPipe_, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(socket_);
    throw std::system_error(error, std::generic_category(), "binding notify socket " + path_);
  }
  receiver_ = std::thread([this] { receive(); });
}

NotifySocket::~NotifySocket() {
  const char stop = 1;
  [[maybe_unused]] const auto written = ::write(stopPipe_[1], &stop, 1);
  receiver_.join();
  ::close(socket_);
  ::close(stopPipe_[0]);
  ::close(stopPipe_[1]);
}

void NotifySocket::receive() {
  char buffer[4096];
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
  for (;;) {
    pollfd waits[2] = {{socket_, POLLIN, 0}, {stopPipe_[0], POLLIN, 0}};
    if (::poll(waits, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (waits[1].revents != 0) return;
    if ((waits[0].revents & POLLIN) == 0) continue;

    iovec data{buffer, sizeof buffer};
    msghdr header{};
    header.msg_iov = &data;
    header.msg_iovlen = 1;
    header.msg_control = control;
    header.msg_controllen = sizeof control;
    const ssize_t size = ::recvmsg(socket_, &header, MSG_DONTWAIT);
    if (size < 0) continue;

    NotifyMessage message;
    message.receivedAt = std::chrono::steady_clock::now();
    for (cmsghdr* part = CMSG_FIRSTHDR(&header); part != nullptr;
         part = CMSG_NXTHDR(&header, part)) {
      if (part->cmsg_level == SOL_SOCKET && part->cmsg_type == SCM_CREDENTIALS) {
        ucred credentials;
        std::memcpy(&credentials, CMSG_DATA(part), sizeof credentials);
        message.senderPid = credentials.pid;
      }
    }
    message.text.assign(buffer, static_cast<std::size_t>(size));
    message.fields = parseNotifyFields(message.text);
    {
      std::lock_guard lock(mutex_);
      messages_.push_back(std::move(message));
    }
    arrived_.notify_all();
  }
}

std::vector<NotifyMessage> NotifySocket::messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

bool NotifySocket::waitFor(const std::function<bool(const std::vector<NotifyMessage>&)>& done,
                           std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return arrived_.wait_for(lock, timeout, [&] { return done(messages_); });
}

std::optional<NotifyMessage> NotifySocket::waitForField(std::string_view key,
                                                        std::string_view value,
                                                        std::chrono::milliseconds timeout) const {
  std::optional<NotifyMessage> found;
  waitFor(
      [&](const std::vector<NotifyMessage>& messages) {
        for (const NotifyMessage& message : messages) {
          if (message.has(key, value)) {
            found = message;
            return true;
          }
        }
        return false;
      },
      timeout);
  return found;
}

}  // namespace pipescan::testing
