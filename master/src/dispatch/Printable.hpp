#pragma once

// What the dispatcher writes of what peers send (their identities, ids,
// error texts, fingerprints): printable, and bounded, before it reaches a
// log line or a file.

#include <string>

#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// A socket identity as printable hex.
std::string printable(const std::string& identity);
// `text` with unprintable characters replaced, at most `limit` bytes.
std::string sanitized(const std::string& text, std::size_t limit);
// Every field printable and at most 256 bytes.
v1::BuildFingerprint sanitized(const v1::BuildFingerprint& given);

}  // namespace sinew::master
