#pragma once

#include <spdlog/spdlog.h>

#include <filesystem>
#include <string>

namespace sinew {

// Sets spdlog's default logger: stderr at `level`, plus `file` (always at
// debug) if given. Call once at program start, before any thread logs.
void setup_logging(const std::string& name, spdlog::level::level_enum level,
                   const std::filesystem::path& file = {});

// Parses "debug", "info", "warn", "error"; throws ConfigError otherwise.
spdlog::level::level_enum parse_log_level(const std::string& text);

}  // namespace sinew
