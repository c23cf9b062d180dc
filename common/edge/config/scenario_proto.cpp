#include "common/edge/config/scenario_proto.hpp"

#include <stdexcept>
#include <string>
#include <type_traits>

#include "common/edge/config/scenario_schema.hpp"

namespace ffteleop {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// from_proto casts enum numbers straight across.
static_assert(static_cast<int>(CommandFilterMode::kFiltered) == config::CommandFilter::FILTERED);
static_assert(static_cast<int>(CommandFilterMode::kExact) == config::CommandFilter::EXACT);
static_assert(static_cast<int>(WaveGuard::kEnergy) == config::Wave::ENERGY);
static_assert(static_cast<int>(WaveGuard::kNone) == config::Wave::NONE);

template <typename T>
constexpr bool is_enum_target =
    std::is_same_v<T, CommandFilterMode> || std::is_same_v<T, WaveGuard>;

template <typename T>
constexpr FieldDescriptor::CppType cpp_type_of() {
  if constexpr (std::is_same_v<T, double>) {
    return FieldDescriptor::CPPTYPE_DOUBLE;
  } else if constexpr (std::is_same_v<T, int>) {
    return FieldDescriptor::CPPTYPE_INT32;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return FieldDescriptor::CPPTYPE_STRING;
  } else {
    static_assert(is_enum_target<T>);
    return FieldDescriptor::CPPTYPE_ENUM;
  }
}

// The schema and the .proto disagreeing is a bug, not a configuration error.
std::vector<const FieldDescriptor*> leaf_path(const scenario_schema::Field& field) {
  std::vector<const FieldDescriptor*> chain = find_field_path(field.path);
  const bool type_ok = std::visit(
      [&chain](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        return !chain.empty() && chain.back()->cpp_type() == cpp_type_of<T>();
      },
      field.target);
  if (!type_ok) {
    throw std::logic_error("scenario schema field " + field.path +
                           " does not match idl/scenario.proto");
  }
  return chain;
}

void write(const scenario_schema::Field& field, Message& root) {
  const std::vector<const FieldDescriptor*> chain = leaf_path(field);
  Message* message = &root;
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    message = message->GetReflection()->MutableMessage(message, chain[i]);
  }
  const FieldDescriptor* leaf = chain.back();
  const auto* reflection = message->GetReflection();
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, double>) reflection->SetDouble(message, leaf, *target);
        if constexpr (std::is_same_v<T, int>) reflection->SetInt32(message, leaf, *target);
        if constexpr (std::is_same_v<T, std::string>) {
          reflection->SetString(message, leaf, *target);
        }
        if constexpr (is_enum_target<T>) {
          reflection->SetEnumValue(message, leaf, static_cast<int>(*target));
        }
      },
      field.target);
}

void read_if_present(const Message& root, const scenario_schema::Field& field) {
  const std::vector<const FieldDescriptor*> chain = leaf_path(field);
  const Message* message = &root;
  for (const FieldDescriptor* f : chain) {
    if (!message->GetReflection()->HasField(*message, f)) return;
    if (f != chain.back()) message = &message->GetReflection()->GetMessage(*message, f);
  }
  const FieldDescriptor* leaf = chain.back();
  const auto* reflection = message->GetReflection();
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, double>) *target = reflection->GetDouble(*message, leaf);
        if constexpr (std::is_same_v<T, int>) *target = reflection->GetInt32(*message, leaf);
        if constexpr (std::is_same_v<T, std::string>) {
          *target = reflection->GetString(*message, leaf);
        }
        if constexpr (is_enum_target<T>) {
          *target = static_cast<T>(reflection->GetEnumValue(*message, leaf));
        }
      },
      field.target);
}

}  // namespace

config::Scenario to_proto(const Scenario& s) {
  Scenario copy = s;  // fields() hands out mutable pointers; reading needs no more
  config::Scenario proto;
  for (const scenario_schema::Field& field : scenario_schema::fields(copy)) write(field, proto);
  return proto;
}

Scenario from_proto(const config::Scenario& proto, const Scenario& base) {
  Scenario s = base;
  for (const scenario_schema::Field& field : scenario_schema::fields(s)) {
    read_if_present(proto, field);
  }
  return s;
}

std::vector<const FieldDescriptor*> find_field_path(std::string_view path) {
  std::vector<const FieldDescriptor*> chain;
  const google::protobuf::Descriptor* message = config::Scenario::descriptor();
  while (true) {
    const std::size_t dot = path.find('.');
    const std::string name(path.substr(0, dot));
    const FieldDescriptor* field = message ? message->FindFieldByName(name) : nullptr;
    if (field == nullptr) return {};
    chain.push_back(field);
    if (dot == std::string_view::npos) return chain;
    message = field->message_type();
    path.remove_prefix(dot + 1);
  }
}

}  // namespace ffteleop
