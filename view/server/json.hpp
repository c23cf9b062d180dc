// A small strict JSON reader for the requests of Foxglove WebSocket clients,
// and the writing helpers of the server's own JSON (docs/view.md, "Server").
//
// The reader accepts RFC 8259 JSON only (no comments, no trailing commas, no
// duplicate object keys, valid UTF-8, \u escapes with paired surrogates) and
// refuses input beyond fixed limits of size, nesting depth and element count,
// so that a client cannot make the server allocate or recurse without bound.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ffteleop::view::json {

struct Limits {
  std::size_t max_bytes = 64 * 1024;  // input text
  std::size_t max_depth = 16;         // nested arrays/objects
  std::size_t max_elements = 8192;    // values in the whole document
};

struct Member;

struct Value {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<Value> array;
  std::vector<Member> object;  // in document order, names unique

  bool is_object() const { return type == Type::kObject; }
  bool is_array() const { return type == Type::kArray; }
  bool is_string() const { return type == Type::kString; }
  bool is_number() const { return type == Type::kNumber; }
  // The member `key` of an object, or nullptr (also when this is no object).
  const Value* find(std::string_view key) const;
  // The number as an unsigned integer when it is integral and in [0, max].
  std::optional<std::uint64_t> as_uint(std::uint64_t max) const;
};

struct Member {
  std::string name;
  Value value;
};

struct ParseResult {
  std::optional<Value> value;  // empty on error
  std::string error;           // "offset N: reason" on error
};

ParseResult parse(std::string_view text, const Limits& limits = {});

// Appends `s` as a JSON string literal (quotes included). Control characters
// and the characters JSON requires are escaped; bytes that are not valid UTF-8
// are written as U+FFFD so that the output is always valid JSON text.
void append_string(std::string& out, std::string_view s);

// Standard base64 (RFC 4648, with padding) of arbitrary bytes.
std::string base64_encode(std::string_view bytes);

}  // namespace ffteleop::view::json
