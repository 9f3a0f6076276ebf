#include "sinew/common/Curve.hpp"

#include <sys/stat.h>
#include <zmq.h>

#include <fstream>

#include "sinew/common/Error.hpp"

namespace sinew {
namespace {

constexpr std::size_t kZ85KeyLength = 40;

bool is_z85_key(const std::string& s) {
  if (s.size() != kZ85KeyLength)
    return false;
  std::uint8_t raw[32];
  return zmq_z85_decode(raw, s.c_str()) != nullptr;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::ifstream open_or_fail(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw ConfigError(file.string() + ": cannot open the key file");
  return in;
}

}  // namespace

bool curve_available() {
  return zmq_has("curve") != 0;
}

CurveKeyPair generate_curve_keypair() {
  if (!curve_available())
    throw Error("this libzmq has no CURVE support (built without libsodium)");
  char pub[41] = {};
  char sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0)
    throw Error("zmq_curve_keypair failed");
  return {pub, sec};
}

void write_curve_keypair(const std::filesystem::path& prefix, const CurveKeyPair& keys) {
  const std::string secret_file = prefix.string() + ".key";
  const std::string public_file = prefix.string() + ".pub";
  {
    std::ofstream out(secret_file, std::ios::trunc);
    if (!out)
      throw Error(secret_file + ": cannot create");
    ::chmod(secret_file.c_str(), 0600);
    out << "# sinew CURVE key pair: keep this file private\n"
        << "public = " << keys.public_key << "\n"
        << "secret = " << keys.secret_key << "\n";
  }
  std::ofstream out(public_file, std::ios::trunc);
  if (!out)
    throw Error(public_file + ": cannot create");
  out << keys.public_key << "\n";
}

CurveKeyPair read_curve_secret(const std::filesystem::path& file) {
  auto in = open_or_fail(file);
  CurveKeyPair keys;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = trim(line);
    if (line.empty() || line[0] == '#')
      continue;
    const auto eq = line.find('=');
    const std::string name = eq == std::string::npos ? "" : trim(line.substr(0, eq));
    const std::string value = eq == std::string::npos ? "" : trim(line.substr(eq + 1));
    if ((name != "public" && name != "secret") || !is_z85_key(value)) {
      throw ConfigError(file.string() + ": line " + std::to_string(n) +
                        ": expected 'public = KEY' or 'secret = KEY' with a 40-character Z85 key");
    }
    (name == "public" ? keys.public_key : keys.secret_key) = value;
  }
  if (keys.public_key.empty() || keys.secret_key.empty()) {
    throw ConfigError(file.string() +
                      ": needs both a public and a secret key (sinew keygen writes one)");
  }
  return keys;
}

std::string read_curve_public(const std::filesystem::path& file) {
  auto in = open_or_fail(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = trim(line);
    if (line.empty() || line[0] == '#')
      continue;
    if (line.rfind("public", 0) == 0 && line.find('=') != std::string::npos) {
      line = trim(line.substr(line.find('=') + 1));
    }
    if (!is_z85_key(line)) {
      throw ConfigError(file.string() + ": line " + std::to_string(n) +
                        ": not a 40-character Z85 public key");
    }
    return line;
  }
  throw ConfigError(file.string() + ": holds no public key");
}

std::set<std::string> read_curve_allowlist(const std::filesystem::path& file) {
  auto in = open_or_fail(file);
  std::set<std::string> keys;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = trim(line);
    if (line.empty() || line[0] == '#') {
      continue;  // '#' is also a Z85 digit: only whole lines are comments
    }
    if (!is_z85_key(line)) {
      throw ConfigError(file.string() + ": line " + std::to_string(n) +
                        ": not a 40-character Z85 public key");
    }
    keys.insert(line);
  }
  return keys;
}

}  // namespace sinew
