#include "sinew/common/Log.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <memory>
#include <vector>

#include "sinew/common/Error.hpp"

namespace sinew {

void setup_logging(const std::string& name, spdlog::level::level_enum level,
                   const std::filesystem::path& file) {
  std::vector<spdlog::sink_ptr> sinks;
  auto console = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  console->set_level(level);
  console->set_pattern("[%H:%M:%S] [%n] %^%l%$ %v");
  sinks.push_back(console);
  if (!file.empty()) {
    auto f = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), false);
    f->set_level(spdlog::level::debug);
    f->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %l %v");
    sinks.push_back(f);
  }
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  logger->set_level(std::min(level, spdlog::level::debug));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

spdlog::level::level_enum parse_log_level(const std::string& text) {
  if (text == "debug")
    return spdlog::level::debug;
  if (text == "info")
    return spdlog::level::info;
  if (text == "warn")
    return spdlog::level::warn;
  if (text == "error")
    return spdlog::level::err;
  throw ConfigError("--log-level: '" + text + "' is not one of: debug, info, warn, error");
}

}  // namespace sinew
