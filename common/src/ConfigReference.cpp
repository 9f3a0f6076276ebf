// The key reference (`sinew keys`, docs/configuration.md): a Markdown table
// of every key, from the schema itself.

#include <google/protobuf/descriptor.h>

#include <string>

#include "ConfigInternal.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/v1/options.pb.h"

namespace sinew {

using namespace config_internal;

namespace {

std::string type_name(const FD* f) {
  switch (f->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
    case FD::CPPTYPE_FLOAT:
      return "number";
    case FD::CPPTYPE_INT32:
    case FD::CPPTYPE_INT64:
    case FD::CPPTYPE_UINT32:
    case FD::CPPTYPE_UINT64:
      return "integer";
    case FD::CPPTYPE_BOOL:
      return "bool";
    case FD::CPPTYPE_STRING:
      return "string";
    case FD::CPPTYPE_ENUM: {
      std::string names;
      for (int i = 0; i < f->enum_type()->value_count(); ++i) {
        std::string n = f->enum_type()->value(i)->name();
        for (auto& c : n)
          c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        names += (i ? " \\| " : "") + n;
      }
      return names;
    }
    case FD::CPPTYPE_MESSAGE:
      return f->message_type()->name() == "Vec3" ? "{x, y, z}" : "section";
  }
  return "";
}

std::string default_text(const FD* f) {
  if (f->is_repeated())
    return "[]";
  switch (f->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
      return format_number(f->default_value_double());
    case FD::CPPTYPE_FLOAT:
      return format_number(f->default_value_float());
    case FD::CPPTYPE_INT32:
      return std::to_string(f->default_value_int32());
    case FD::CPPTYPE_INT64:
      return std::to_string(f->default_value_int64());
    case FD::CPPTYPE_UINT32:
      return std::to_string(f->default_value_uint32());
    case FD::CPPTYPE_UINT64:
      return std::to_string(f->default_value_uint64());
    case FD::CPPTYPE_BOOL:
      return f->default_value_bool() ? "true" : "false";
    case FD::CPPTYPE_STRING:
      return f->default_value_string().empty() ? "" : "\"" + f->default_value_string() + "\"";
    case FD::CPPTYPE_ENUM: {
      std::string n = f->default_value_enum()->name();
      for (auto& c : n)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return n;
    }
    case FD::CPPTYPE_MESSAGE:
      return "";
  }
  return "";
}

void reference_rows(const pb::Descriptor* d, const std::string& path, std::string& out, int depth) {
  for (int i = 0; i < d->field_count(); ++i) {
    const FD* f = d->field(i);
    const std::string key = join(path, f->name()) + (f->is_repeated() ? "[]" : "");
    const auto& o = f->options();
    std::string range;
    if (o.HasExtension(v1::range_min) || o.HasExtension(v1::range_max)) {
      range = (o.HasExtension(v1::range_min) ? format_number(o.GetExtension(v1::range_min)) : "") +
              " .. " +
              (o.HasExtension(v1::range_max) ? format_number(o.GetExtension(v1::range_max)) : "");
    }
    std::string help = o.GetExtension(v1::help);
    if (f->containing_oneof() != nullptr) {
      help = "one of " + f->containing_oneof()->name() + (help.empty() ? "" : "; " + help);
    }
    out += "| `" + key + "` | " + type_name(f) + " | " + default_text(f) + " | " + range + " | " +
           o.GetExtension(v1::unit) + " | " + help + " |\n";
    if (f->cpp_type() == FD::CPPTYPE_MESSAGE && f->message_type()->name() != "Vec3" && depth < 6) {
      reference_rows(f->message_type(), key, out, depth + 1);
    }
  }
}

}  // namespace

std::string config_reference_markdown() {
  std::string out =
      "| key | type | default | range | unit | meaning |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  reference_rows(ExperimentConfig::descriptor(), "", out, 0);
  return out;
}

}  // namespace sinew
