#include "sinew/common/Protocol.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <unistd.h>

namespace sinew {

std::string encode_envelope(const v1::Envelope& envelope) {
  return envelope.SerializeAsString();
}

DecodeStatus decode_envelope(std::string_view header, std::string_view body, std::size_t max_bytes,
                             v1::Envelope& out) {
  if (header != kProtocolHeader)
    return DecodeStatus::kBadHeader;
  if (body.size() > max_bytes)
    return DecodeStatus::kTooLarge;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(body.data()),
                                            static_cast<int>(body.size()));
  in.SetTotalBytesLimit(static_cast<int>(max_bytes));
  out.Clear();
  if (!out.MergeFromCodedStream(&in) || !in.ConsumedEntireMessage()) {
    return DecodeStatus::kMalformed;
  }
  if (out.body_case() == v1::Envelope::BODY_NOT_SET)
    return DecodeStatus::kMalformed;
  return DecodeStatus::kOk;
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kBadHeader:
      return "wrong protocol header";
    case DecodeStatus::kTooLarge:
      return "message over the size limit";
    case DecodeStatus::kMalformed:
      return "malformed message";
  }
  return "unknown";
}

std::string host_name() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

std::optional<TcpEndpoint> split_tcp_endpoint(std::string_view endpoint) {
  constexpr std::string_view tcp = "tcp://";
  if (!endpoint.starts_with(tcp))
    return std::nullopt;
  const std::string_view rest = endpoint.substr(tcp.size());
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos)
    return std::nullopt;
  return TcpEndpoint{rest.substr(0, colon), rest.substr(colon + 1)};
}

std::string endpoint_problem(std::string_view endpoint, bool bind) {
  const std::string expected =
      bind ? "expected tcp://ADDRESS:PORT (e.g. tcp://0.0.0.0:5555, or tcp://127.0.0.1:* for a "
             "free port) or ipc://PATH"
           : "expected tcp://HOST:PORT (e.g. tcp://10.0.0.5:5555) or ipc://PATH";
  constexpr std::string_view ipc = "ipc://";
  if (endpoint.starts_with(ipc)) {
    return endpoint.size() > ipc.size() ? "" : "no path after ipc://; " + expected;
  }
  if (!endpoint.starts_with("tcp://")) {
    return "not a ZeroMQ endpoint; " + expected;
  }
  const std::optional<TcpEndpoint> tcp = split_tcp_endpoint(endpoint);
  if (!tcp) {
    return "no port; " + expected;
  }
  const std::string_view host = tcp->host;
  const std::string_view port = tcp->port;
  if (host.empty()) {
    return "no host; " + expected;
  }
  if (host == "*" && !bind) {
    return "* is a host to bind, not to connect to; " + expected;
  }
  if (port == "*") {
    return bind ? "" : "* is a port to bind, not to connect to; " + expected;
  }
  const int lowest = bind ? 0 : 1;  // binding port 0, as *, takes a free one
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string_view::npos ||
      std::stoi(std::string(port)) < lowest || std::stoi(std::string(port)) > 65535) {
    return "port '" + std::string(port) + "' is not a number from " + std::to_string(lowest) +
           " to 65535; " + expected;
  }
  return "";
}

}  // namespace sinew
