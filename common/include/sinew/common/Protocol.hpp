#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "sinew/v1/wire.pb.h"

namespace sinew {

// Every message between master and worker is two ZeroMQ frames (after the
// ROUTER's identity frame): this header, then one serialised v1::Envelope.
// The version is in the header so a mismatched peer is told apart before any
// parsing (docs/protocol.md).
inline constexpr std::string_view kProtocolHeader = "SINEW01";
inline constexpr std::uint32_t kProtocolVersion = 1;

std::string encode_envelope(const v1::Envelope& envelope);

enum class DecodeStatus {
  kOk,
  kBadHeader,  // not our protocol, or another version of it
  kTooLarge,   // body over the size limit: refused before parsing
  kMalformed,  // the body does not parse, or holds no message
};

// Checks the header and size, then parses. Never throws.
DecodeStatus decode_envelope(std::string_view header, std::string_view body, std::size_t max_bytes,
                             v1::Envelope& out);

const char* to_string(DecodeStatus status);

// What is wrong with a ZeroMQ endpoint given on a command line, or "" if it
// looks usable: tcp://HOST:PORT (HOST a name, an address, [IPv6] or, to
// bind, * or an interface; PORT 1-65535, or * or 0 to bind a free one) or
// ipc://PATH. Whether the host resolves is left to ZeroMQ.
std::string endpoint_problem(std::string_view endpoint, bool bind);

// The host and port of tcp://HOST:PORT (an IPv6 host keeps its brackets),
// or nothing if `endpoint` is not tcp:// or has no ':' after the scheme.
struct TcpEndpoint {
  std::string_view host;
  std::string_view port;
};
std::optional<TcpEndpoint> split_tcp_endpoint(std::string_view endpoint);

// This machine's name (gethostname), as a worker's hello gives it.
std::string host_name();

}  // namespace sinew
