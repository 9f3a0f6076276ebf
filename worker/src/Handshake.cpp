#include "Handshake.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zmq.h>

#include <cerrno>
#include <cstdio>
#include <optional>
#include <string_view>

#include "sinew/common/Protocol.hpp"

namespace sinew::worker {

using Clock = std::chrono::steady_clock;

std::string handshake_problem(std::uint16_t event, std::uint32_t value, bool curve) {
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
    return "the master refused this worker's CURVE key (ZAP status " + std::to_string(value) +
           "): add its public key (the .pub beside --curve-key) to the master's --allow-workers "
           "file";
  }
  std::string detail;
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%08x", value);
    detail = std::string("ZMTP error ") + code;
  } else {
    detail = zmq_strerror(static_cast<int>(value));
  }
  // Two plaintext peers always complete their handshake: one that fails
  // is a mismatch of security settings.
  return (curve ? std::string("the master does not speak CURVE, or --master-key is not its "
                              "public key")
                : std::string("the master speaks CURVE: give this worker --curve-key and "
                              "--master-key")) +
         " (the security handshake failed: " + detail + ")";
}

bool zmtp_peer_answers(const std::string& endpoint, std::chrono::milliseconds wait) {
  const std::optional<TcpEndpoint> tcp = split_tcp_endpoint(endpoint);
  if (!tcp)
    return true;
  std::string_view host = tcp->host;
  if (host.size() > 1 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* address = nullptr;
  if (::getaddrinfo(std::string(host).c_str(), std::string(tcp->port).c_str(), &hints, &address) !=
      0)
    return true;
  const int fd = ::socket(address->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  bool answered = false;
  if (fd >= 0) {
    const auto end = Clock::now() + wait;
    ::connect(fd, address->ai_addr, address->ai_addrlen);  // EINPROGRESS; poll says when
    pollfd p{fd, POLLIN, 0};  // data, or the end of the connection (POLLHUP, POLLERR)
    while (true) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
      const int ready = left > 0 ? ::poll(&p, 1, static_cast<int>(left)) : 0;
      if (ready < 0 && errno == EINTR)
        continue;
      if (ready <= 0)
        break;  // nothing within `wait`
      unsigned char first = 0;
      const ssize_t n = ::recv(fd, &first, 1, 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR))
        continue;
      answered = n == 1 && first == 0xFF;
      break;  // a byte, or closed, refused or reset
    }
    ::close(fd);
  }
  ::freeaddrinfo(address);
  return answered;
}

}  // namespace sinew::worker
