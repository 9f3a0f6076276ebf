#pragma once

#include <filesystem>
#include <set>
#include <string>

namespace sinew {

// CURVE key pairs in Z85 text (40 characters each), as ZeroMQ takes them.
struct CurveKeyPair {
  std::string public_key;
  std::string secret_key;
};

// Whether this libzmq was built with CURVE (libsodium).
bool curve_available();

// A fresh key pair; throws sinew::Error if CURVE is unavailable.
CurveKeyPair generate_curve_keypair();

// Key files. A secret key file (mode 0600) holds "public = ..." and
// "secret = ..." lines; a public key file holds the public key alone; an
// allowlist holds one public key per line (a line starting with '#' is a comment). Readers
// throw ConfigError naming the file and line on anything malformed.
void write_curve_keypair(const std::filesystem::path& prefix, const CurveKeyPair& keys);
CurveKeyPair read_curve_secret(const std::filesystem::path& file);
std::string read_curve_public(const std::filesystem::path& file);
std::set<std::string> read_curve_allowlist(const std::filesystem::path& file);

}  // namespace sinew
