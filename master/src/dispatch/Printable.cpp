#include "dispatch/Printable.hpp"

#include <cstdio>

namespace sinew::master {

std::string printable(const std::string& identity) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : identity) {
    out += hex[c >> 4];
    out += hex[c & 15];
  }
  return out;
}

// A peer's self-description, fit for one log line: printable ASCII only,
// bounded in length (hostile peers must not forge log lines).
std::string sanitized(const std::string& text, std::size_t limit) {
  std::string out;
  for (char c : text.substr(0, limit)) {
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return out;
}

// A peer's fingerprint with every field made printable and bounded.
v1::BuildFingerprint sanitized(const v1::BuildFingerprint& given) {
  v1::BuildFingerprint out;
  const auto* descriptor = v1::BuildFingerprint::descriptor();
  const auto* reflection = v1::BuildFingerprint::GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const auto* field = descriptor->field(i);
    if (reflection->HasField(given, field))
      reflection->SetString(&out, field, sanitized(reflection->GetString(given, field), 256));
  }
  return out;
}

}  // namespace sinew::master
