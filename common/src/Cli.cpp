#include "sinew/common/Cli.hpp"

#include <google/protobuf/descriptor.h>

#include <charconv>
#include <cmath>
#include <iostream>
#include <limits>

#include "sinew/common/Error.hpp"
#include "sinew/v1/options.pb.h"

namespace sinew::cli {
namespace {

template <typename Int>
CLI::Validator range_validator(Int min, Int max) {
  const std::string range = std::to_string(min) + " to " + std::to_string(max);
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        Int value{};
        const char* begin = text.data();
        const char* end = begin + text.size();
        if (begin != end && *begin == '+')
          ++begin;
        const auto [ptr, ec] = std::from_chars(begin, end, value);
        if (ec != std::errc() || ptr != end || begin == end || value < min || value > max) {
          return "'" + text + "' is not an integer from " + range;
        }
        text = std::to_string(value);
        return {};
      },
      "INT in " + range);
}

}  // namespace

CLI::Validator integer_range(std::int64_t min, std::int64_t max) {
  return range_validator<std::int64_t>(min, max);
}

CLI::Validator unsigned_range(std::uint64_t min, std::uint64_t max) {
  return range_validator<std::uint64_t>(min, max);
}

CLI::Validator range_of_key(const google::protobuf::Descriptor* message, std::string_view key) {
  namespace pb = google::protobuf;
  const pb::FieldDescriptor* field = nullptr;
  std::size_t start = 0;
  while (message != nullptr) {
    const auto dot = key.find('.', start);
    const std::string part(key.substr(start, dot == std::string_view::npos ? dot : dot - start));
    field = message->FindFieldByName(part);
    if (field == nullptr || dot == std::string_view::npos)
      break;
    message = field->message_type();
    start = dot + 1;
  }
  if (field == nullptr)
    throw Error("no config key " + std::string(key));  // a programming error
  const auto& o = field->options();
  const bool is_unsigned = field->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32 ||
                           field->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT64;
  if (is_unsigned) {
    const std::uint64_t hi = field->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32
                                 ? std::numeric_limits<std::uint32_t>::max()
                                 : std::numeric_limits<std::uint64_t>::max();
    return unsigned_range(
        o.HasExtension(v1::range_min) ? static_cast<std::uint64_t>(o.GetExtension(v1::range_min))
                                      : 0,
        o.HasExtension(v1::range_max) ? static_cast<std::uint64_t>(o.GetExtension(v1::range_max))
                                      : hi);
  }
  const bool wide = field->cpp_type() == pb::FieldDescriptor::CPPTYPE_INT64;
  const std::int64_t lo =
      wide ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int32_t>::min();
  const std::int64_t hi =
      wide ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int32_t>::max();
  return integer_range(
      o.HasExtension(v1::range_min) ? static_cast<std::int64_t>(o.GetExtension(v1::range_min)) : lo,
      o.HasExtension(v1::range_max) ? static_cast<std::int64_t>(o.GetExtension(v1::range_max))
                                    : hi);
}

void add_version(CLI::App& app, const std::string& program) {
  app.set_version_flag("--version", program + " " + kVersion);
}

int parse_error_exit(const CLI::App& app, const CLI::ParseError& e, const std::string& program) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
    return app.exit(e);  // --help, --version: printed on stdout
  }
  std::cerr << program << ": " << e.what() << " (see --help)\n";
  return kExitUsage;
}

}  // namespace sinew::cli
