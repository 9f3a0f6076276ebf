#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace sinew::worker {

// What a failed ZeroMQ handshake means for this worker, from the socket
// monitor's event (ZMQ_EVENT_HANDSHAKE_FAILED_*) and its value.
std::string handshake_problem(std::uint16_t event, std::uint32_t value, bool curve);

// Whether a ZeroMQ peer answers at a tcp:// endpoint within `wait`: a ZMTP
// peer sends its greeting (first byte 0xFF) as soon as a connection opens. A
// relay, tunnel or port forward whose master is down accepts the worker's
// connection and closes it without a byte, and ZeroMQ reports that as a
// failed handshake too; such failures say nothing about the keys. Endpoints
// it cannot probe (ipc://, unparsable) count as answering.
bool zmtp_peer_answers(const std::string& endpoint, std::chrono::milliseconds wait);

// Failed handshakes, over sessions. One that may be a relay's (the connection
// closed before the master answered) counts only while a ZMTP peer answers
// and no relay has been seen without its master for a while: ZeroMQ tells of
// failures after the fact, so those of connections made while the master was
// down may be read just after it came up.
struct Handshakes {
  int refused = 0;  // in a row
  std::chrono::steady_clock::time_point
      master_missing;  // when a relay was last seen without its master
};
inline constexpr std::chrono::seconds kRelayGrace{2};

}  // namespace sinew::worker
