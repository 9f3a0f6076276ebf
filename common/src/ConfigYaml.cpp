// Proto-YAML reflection: the proto config messages are the schema. YAML to
// message (fill), ranges, defaults filled in and cleared, message to YAML.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <yaml-cpp/yaml.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <type_traits>

#include "ConfigInternal.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/v1/options.pb.h"

namespace sinew {
namespace config_internal {

void fail(const std::string& where, const std::string& path, const std::string& what) {
  std::string prefix = where.empty() ? "" : where + ": ";
  if (!path.empty())
    prefix += path + ": ";
  throw ConfigError(prefix + what);
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string format_number(double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

}  // namespace config_internal

using namespace config_internal;

namespace {

std::string scalar_of(const YAML::Node& node, const std::string& where, const std::string& path,
                      const char* expected) {
  if (!node.IsScalar()) {
    fail(where, path,
         std::string("expected ") + expected + ", got " +
             (node.IsMap()        ? "a mapping"
              : node.IsSequence() ? "a list"
                                  : "no value"));
  }
  return node.Scalar();
}

double parse_double(const std::string& text, const std::string& where, const std::string& path) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (!text.empty() && *begin == '+')
    ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty() || !std::isfinite(value)) {
    fail(where, path, "expected a number, got '" + text + "'");
  }
  return value;
}

template <typename Int>
Int parse_int(const std::string& text, const std::string& where, const std::string& path) {
  if constexpr (std::is_unsigned_v<Int>) {
    std::int64_t negative = 0;
    const auto [p, e] = std::from_chars(text.data(), text.data() + text.size(), negative);
    if (e == std::errc() && p == text.data() + text.size() && negative < 0)
      fail(where, path, text + " is below the minimum 0");
  }
  Int value{};
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    fail(where, path, "'" + text + "' does not fit the field's integer type");
  }
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    fail(where, path, "expected an integer, got '" + text + "'");
  }
  return value;
}

bool parse_bool(const std::string& text, const std::string& where, const std::string& path) {
  if (text == "true" || text == "True" || text == "yes")
    return true;
  if (text == "false" || text == "False" || text == "no")
    return false;
  fail(where, path, "expected true or false, got '" + text + "'");
}

const pb::EnumValueDescriptor* parse_enum(const pb::EnumDescriptor* type, const std::string& text,
                                          const std::string& where, const std::string& path) {
  for (int i = 0; i < type->value_count(); ++i) {
    const auto* value = type->value(i);
    std::string lower = value->name();
    for (auto& c : lower)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (text == value->name() || text == lower)
      return value;
  }
  std::string names;
  for (int i = 0; i < type->value_count(); ++i) {
    std::string lower = type->value(i)->name();
    for (auto& c : lower)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    names += (i ? ", " : "") + lower;
  }
  fail(where, path, "'" + text + "' is not one of: " + names);
}

void set_scalar(const YAML::Node& node, pb::Message& msg, const FD* field, bool repeated,
                const std::string& where, const std::string& path) {
  const auto* refl = msg.GetReflection();
  switch (field->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
    case FD::CPPTYPE_FLOAT: {
      double v = parse_double(scalar_of(node, where, path, "a number"), where, path);
      if (field->cpp_type() == FD::CPPTYPE_DOUBLE) {
        repeated ? refl->AddDouble(&msg, field, v) : refl->SetDouble(&msg, field, v);
      } else {
        auto f = static_cast<float>(v);
        repeated ? refl->AddFloat(&msg, field, f) : refl->SetFloat(&msg, field, f);
      }
      break;
    }
    case FD::CPPTYPE_INT32: {
      auto v = parse_int<std::int32_t>(scalar_of(node, where, path, "an integer"), where, path);
      repeated ? refl->AddInt32(&msg, field, v) : refl->SetInt32(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_INT64: {
      auto v = parse_int<std::int64_t>(scalar_of(node, where, path, "an integer"), where, path);
      repeated ? refl->AddInt64(&msg, field, v) : refl->SetInt64(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_UINT32: {
      auto v = parse_int<std::uint32_t>(scalar_of(node, where, path, "an integer"), where, path);
      repeated ? refl->AddUInt32(&msg, field, v) : refl->SetUInt32(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_UINT64: {
      auto v = parse_int<std::uint64_t>(scalar_of(node, where, path, "an integer"), where, path);
      repeated ? refl->AddUInt64(&msg, field, v) : refl->SetUInt64(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_BOOL: {
      bool v = parse_bool(scalar_of(node, where, path, "true or false"), where, path);
      repeated ? refl->AddBool(&msg, field, v) : refl->SetBool(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_ENUM: {
      const auto* v =
          parse_enum(field->enum_type(), scalar_of(node, where, path, "a name"), where, path);
      repeated ? refl->AddEnum(&msg, field, v) : refl->SetEnum(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_STRING: {
      std::string v = scalar_of(node, where, path, "a string");
      repeated ? refl->AddString(&msg, field, v) : refl->SetString(&msg, field, v);
      break;
    }
    case FD::CPPTYPE_MESSAGE:
      break;  // handled by the caller
  }
}

double numeric_value(const pb::Message& msg, const FD* field, int index) {
  const auto* refl = msg.GetReflection();
  const bool rep = index >= 0;
  switch (field->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
      return rep ? refl->GetRepeatedDouble(msg, field, index) : refl->GetDouble(msg, field);
    case FD::CPPTYPE_FLOAT:
      return rep ? refl->GetRepeatedFloat(msg, field, index) : refl->GetFloat(msg, field);
    case FD::CPPTYPE_INT32:
      return rep ? refl->GetRepeatedInt32(msg, field, index) : refl->GetInt32(msg, field);
    case FD::CPPTYPE_INT64:
      return static_cast<double>(rep ? refl->GetRepeatedInt64(msg, field, index)
                                     : refl->GetInt64(msg, field));
    case FD::CPPTYPE_UINT32:
      return rep ? refl->GetRepeatedUInt32(msg, field, index) : refl->GetUInt32(msg, field);
    case FD::CPPTYPE_UINT64:
      return static_cast<double>(rep ? refl->GetRepeatedUInt64(msg, field, index)
                                     : refl->GetUInt64(msg, field));
    default:
      return 0.0;
  }
}

void check_ranges(const pb::Message& msg, const std::string& where, const std::string& path) {
  const auto* refl = msg.GetReflection();
  std::vector<const FD*> fields;
  refl->ListFields(msg, &fields);
  for (const FD* field : fields) {
    const std::string key_path = join(path, field->name());
    if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      if (field->is_repeated()) {
        for (int i = 0; i < refl->FieldSize(msg, field); ++i) {
          check_ranges(refl->GetRepeatedMessage(msg, field, i), where,
                       key_path + "[" + std::to_string(i) + "]");
        }
      } else {
        check_ranges(refl->GetMessage(msg, field), where, key_path);
      }
      continue;
    }
    const auto& opts = field->options();
    const bool has_min = opts.HasExtension(v1::range_min);
    const bool has_max = opts.HasExtension(v1::range_max);
    if (!has_min && !has_max)
      continue;
    const int count = field->is_repeated() ? refl->FieldSize(msg, field) : 1;
    for (int i = 0; i < count; ++i) {
      const double v = numeric_value(msg, field, field->is_repeated() ? i : -1);
      const std::string p =
          field->is_repeated() ? key_path + "[" + std::to_string(i) + "]" : key_path;
      if (has_min && v < opts.GetExtension(v1::range_min)) {
        fail(where, p,
             format_number(v) + " is below the minimum " +
                 format_number(opts.GetExtension(v1::range_min)));
      }
      if (has_max && v > opts.GetExtension(v1::range_max)) {
        fail(where, p,
             format_number(v) + " is above the maximum " +
                 format_number(opts.GetExtension(v1::range_max)));
      }
    }
  }
}

void emit_scalar(YAML::Emitter& out, const pb::Message& msg, const FD* field, int index) {
  const auto* refl = msg.GetReflection();
  const bool rep = index >= 0;
  switch (field->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
    case FD::CPPTYPE_FLOAT:
      out << format_number(numeric_value(msg, field, index));
      break;
    case FD::CPPTYPE_INT32:
    case FD::CPPTYPE_INT64:
      out << std::to_string(rep ? refl->GetRepeatedInt64(msg, field, index)
                                : (field->cpp_type() == FD::CPPTYPE_INT32
                                       ? refl->GetInt32(msg, field)
                                       : refl->GetInt64(msg, field)));
      break;
    case FD::CPPTYPE_UINT32:
      out << std::to_string(rep ? refl->GetRepeatedUInt32(msg, field, index)
                                : refl->GetUInt32(msg, field));
      break;
    case FD::CPPTYPE_UINT64:
      out << std::to_string(rep ? refl->GetRepeatedUInt64(msg, field, index)
                                : refl->GetUInt64(msg, field));
      break;
    case FD::CPPTYPE_BOOL:
      out << ((rep ? refl->GetRepeatedBool(msg, field, index) : refl->GetBool(msg, field))
                  ? "true"
                  : "false");
      break;
    case FD::CPPTYPE_ENUM: {
      std::string name =
          (rep ? refl->GetRepeatedEnum(msg, field, index) : refl->GetEnum(msg, field))->name();
      for (auto& c : name)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      out << name;
      break;
    }
    case FD::CPPTYPE_STRING:
      out << YAML::DoubleQuoted
          << (rep ? refl->GetRepeatedString(msg, field, index) : refl->GetString(msg, field));
      break;
    case FD::CPPTYPE_MESSAGE:
      break;
  }
}

void emit(YAML::Emitter& out, const pb::Message& msg) {
  const auto* refl = msg.GetReflection();
  std::vector<const FD*> fields;
  refl->ListFields(msg, &fields);  // in field-number order
  out << YAML::BeginMap;
  for (const FD* field : fields) {
    out << YAML::Key << field->name() << YAML::Value;
    if (field->is_repeated()) {
      out << YAML::BeginSeq;
      for (int i = 0; i < refl->FieldSize(msg, field); ++i) {
        if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
          emit(out, refl->GetRepeatedMessage(msg, field, i));
        } else {
          emit_scalar(out, msg, field, i);
        }
      }
      out << YAML::EndSeq;
    } else if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      emit(out, refl->GetMessage(msg, field));
    } else {
      emit_scalar(out, msg, field, -1);
    }
  }
  out << YAML::EndMap;
}

}  // namespace

namespace config_internal {

// yaml-cpp keeps both entries of a key given twice in a mapping, and the
// later would silently win: refuse it, naming both lines.
void check_duplicate_keys(const YAML::Node& node, const std::string& where,
                          const std::string& path) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      check_duplicate_keys(node[i], where, path + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap())
    return;
  std::map<std::string, int> lines;
  for (const auto& item : node) {
    if (!item.first.IsScalar())
      continue;  // fill() says what is wrong with it
    const std::string key = item.first.Scalar();
    const int line = item.first.Mark().line + 1;
    const auto [it, fresh] = lines.emplace(key, line);
    if (!fresh) {
      fail(where, join(path, key),
           "given twice (lines " + std::to_string(it->second) + " and " + std::to_string(line) +
               "); keep one");
    }
    check_duplicate_keys(item.second, where, join(path, key));
  }
}

void fill(const YAML::Node& node, pb::Message& msg, const std::string& where,
          const std::string& path) {
  if (node.IsNull())
    return;  // an empty section keeps its defaults
  if (!node.IsMap())
    fail(where, path, "expected a mapping of keys to values");
  const auto* desc = msg.GetDescriptor();
  const auto* refl = msg.GetReflection();
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    const std::string key_path = join(path, key);
    const FD* field = desc->FindFieldByName(key);
    if (field == nullptr)
      fail(where, key_path, unknown_key(*desc, path, key));
    if (field->containing_oneof() != nullptr) {
      const FD* set = refl->GetOneofFieldDescriptor(msg, field->containing_oneof());
      if (set != nullptr && set != field) {
        fail(where, key_path, "cannot be given together with '" + set->name() + "'");
      }
    }
    const YAML::Node& value = item.second;
    if (field->is_repeated()) {
      if (!value.IsSequence())
        fail(where, key_path, "expected a list");
      refl->ClearField(&msg, field);
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string elem_path = key_path + "[" + std::to_string(i) + "]";
        if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
          fill(value[i], *refl->AddMessage(&msg, field), where, elem_path);
        } else {
          set_scalar(value[i], msg, field, true, where, elem_path);
        }
      }
    } else if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      fill(value, *refl->MutableMessage(&msg, field), where, key_path);
    } else {
      if (value.IsNull())
        fail(where, key_path, "has no value");
      set_scalar(value, msg, field, false, where, key_path);
    }
  }
}

}  // namespace config_internal

void yaml_to_message(const YAML::Node& node, pb::Message& msg, const std::string& where) {
  fill(node, msg, where, "");
}

void validate_ranges(const pb::Message& msg, const std::string& where) {
  check_ranges(msg, where, "");
}

namespace {

// Hands every message of `msg`'s repeated message fields to `recurse`, and
// every singular field to `visit`.
template <typename Visit>
void for_each_field(pb::Message& msg, void (*recurse)(pb::Message&), Visit visit) {
  const auto* desc = msg.GetDescriptor();
  const auto* refl = msg.GetReflection();
  for (int i = 0; i < desc->field_count(); ++i) {
    const FD* field = desc->field(i);
    if (!field->is_repeated()) {
      visit(field);
    } else if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      for (int k = 0; k < refl->FieldSize(msg, field); ++k)
        recurse(*refl->MutableRepeatedMessage(&msg, field, k));
    }
  }
}

}  // namespace

void materialize_defaults(pb::Message& msg) {
  const auto* refl = msg.GetReflection();
  for_each_field(msg, materialize_defaults, [&](const FD* field) {
    if (field->containing_oneof() != nullptr && !refl->HasField(msg, field))
      return;
    switch (field->cpp_type()) {
      case FD::CPPTYPE_MESSAGE:
        materialize_defaults(*refl->MutableMessage(&msg, field));
        break;
      case FD::CPPTYPE_DOUBLE:
        refl->SetDouble(&msg, field, refl->GetDouble(msg, field));
        break;
      case FD::CPPTYPE_FLOAT:
        refl->SetFloat(&msg, field, refl->GetFloat(msg, field));
        break;
      case FD::CPPTYPE_INT32:
        refl->SetInt32(&msg, field, refl->GetInt32(msg, field));
        break;
      case FD::CPPTYPE_INT64:
        refl->SetInt64(&msg, field, refl->GetInt64(msg, field));
        break;
      case FD::CPPTYPE_UINT32:
        refl->SetUInt32(&msg, field, refl->GetUInt32(msg, field));
        break;
      case FD::CPPTYPE_UINT64:
        refl->SetUInt64(&msg, field, refl->GetUInt64(msg, field));
        break;
      case FD::CPPTYPE_BOOL:
        refl->SetBool(&msg, field, refl->GetBool(msg, field));
        break;
      case FD::CPPTYPE_ENUM:
        refl->SetEnum(&msg, field, refl->GetEnum(msg, field));
        break;
      case FD::CPPTYPE_STRING:
        refl->SetString(&msg, field, refl->GetString(msg, field));
        break;
    }
  });
}

namespace {

bool holds_default(const pb::Message& msg, const FD* field) {
  const auto* refl = msg.GetReflection();
  switch (field->cpp_type()) {
    case FD::CPPTYPE_DOUBLE:
      return std::bit_cast<std::uint64_t>(refl->GetDouble(msg, field)) ==
             std::bit_cast<std::uint64_t>(field->default_value_double());
    case FD::CPPTYPE_FLOAT:
      return std::bit_cast<std::uint32_t>(refl->GetFloat(msg, field)) ==
             std::bit_cast<std::uint32_t>(field->default_value_float());
    case FD::CPPTYPE_INT32:
      return refl->GetInt32(msg, field) == field->default_value_int32();
    case FD::CPPTYPE_INT64:
      return refl->GetInt64(msg, field) == field->default_value_int64();
    case FD::CPPTYPE_UINT32:
      return refl->GetUInt32(msg, field) == field->default_value_uint32();
    case FD::CPPTYPE_UINT64:
      return refl->GetUInt64(msg, field) == field->default_value_uint64();
    case FD::CPPTYPE_BOOL:
      return refl->GetBool(msg, field) == field->default_value_bool();
    case FD::CPPTYPE_ENUM:
      return refl->GetEnumValue(msg, field) == field->default_value_enum()->number();
    case FD::CPPTYPE_STRING:
      return refl->GetString(msg, field) == field->default_value_string();
    case FD::CPPTYPE_MESSAGE:
      return false;
  }
  return false;
}

}  // namespace

void clear_defaults(pb::Message& msg) {
  const auto* refl = msg.GetReflection();
  for_each_field(msg, clear_defaults, [&](const FD* field) {
    if (!refl->HasField(msg, field))
      return;
    if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      clear_defaults(*refl->MutableMessage(&msg, field));
    } else if (field->containing_oneof() == nullptr && holds_default(msg, field)) {
      refl->ClearField(&msg, field);
    }
  });
}

std::string message_to_yaml(const pb::Message& msg) {
  YAML::Emitter out;
  emit(out, msg);
  return std::string(out.c_str()) + "\n";
}

}  // namespace sinew
