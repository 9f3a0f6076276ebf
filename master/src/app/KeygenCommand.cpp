// sinew keygen: a CURVE key pair for a master or a worker.

#include <filesystem>
#include <iostream>
#include <memory>

#include "app/Commands.hpp"
#include "sinew/common/Curve.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::app {
namespace {

struct KeygenArgs {
  std::string prefix;
  bool force = false;
};

// A secret key is not replaced by accident: over an existing pair it needs --force.
int command_keygen(const KeygenArgs& a) {
  for (const char* ext : {".key", ".pub"}) {
    if (!a.force && std::filesystem::exists(a.prefix + ext)) {
      throw ConfigError(a.prefix + ext +
                        ": already exists; give --force to replace the key pair (workers and "
                        "masters holding the old public key will no longer be admitted)");
    }
  }
  write_curve_keypair(a.prefix, generate_curve_keypair());
  std::cout << "wrote " << a.prefix << ".key (secret) and " << a.prefix << ".pub (public)\n";
  return 0;
}

}  // namespace

void add_keygen_command(CLI::App& app, Action& action) {
  auto a = std::make_shared<KeygenArgs>();
  auto* cmd = app.add_subcommand(
      "keygen", "Write a CURVE key pair: PREFIX.key (secret, mode 0600) and PREFIX.pub");
  cmd->add_option("prefix", a->prefix, "Path prefix of the two files")->required();
  cmd->add_flag("--force", a->force, "Replace a key pair that is already there");
  cmd->final_callback([&action, a] { action = [a] { return command_keygen(*a); }; });
}

}  // namespace sinew::app
