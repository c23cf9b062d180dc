#include "common/edge/config/scenario_io.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <utility>

#include "common/edge/config/scenario_proto.hpp"
#include "common/edge/config/scenario_schema.hpp"

namespace ffteleop {
namespace {

namespace pb = google::protobuf;

constexpr std::size_t kMaxFileBytes = std::size_t{1} << 20;
constexpr std::string_view kSetSource = "--set";

struct Location {
  int line;  // 1-based, as editors count
  int column;
};

std::string located(std::string_view source, std::optional<Location> at, std::string_view message) {
  std::string out(source);
  if (at) out += ":" + std::to_string(at->line) + ":" + std::to_string(at->column);
  return out + ": " + std::string(message);
}

std::string one_line(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      constexpr std::string_view kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

// Keeps the first error only: the parser stops there anyway.
class FirstErrorCollector : public pb::io::ErrorCollector {
 public:
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (!message_) {
      location_ = Location{line + 1, column + 1};  // the tokenizer counts from 0
      message_ = message;
    }
  }

  std::optional<Location> location() const { return location_; }
  const std::optional<std::string>& message() const { return message_; }

 private:
  std::optional<Location> location_;
  std::optional<std::string> message_;
};

// Edits that turn `a` into each prefix of `b`: the last entry is the edit
// distance, the smallest how far `a` is from abbreviating `b`.
std::vector<std::size_t> edits_to_prefixes(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitute});
    }
  }
  return row;
}

// The candidate `name` most likely meant: one that ends with it (a forgotten
// section), else the one it abbreviates with the fewest typos (a forgotten unit
// suffix, a misspelling), if they are few.
std::optional<std::string> closest(std::string_view name,
                                   const std::vector<std::string>& candidates) {
  if (name.empty()) return std::nullopt;
  for (const std::string& c : candidates) {
    if (c.ends_with("." + std::string(name))) return c;
  }
  std::optional<std::string> best;
  auto best_score = std::pair{std::max<std::size_t>(2, name.size() / 3) + 1, std::size_t{0}};
  for (const std::string& c : candidates) {
    const std::vector<std::size_t> edits = edits_to_prefixes(name, c);
    const auto score = std::pair{*std::min_element(edits.begin(), edits.end()), edits.back()};
    if (score < best_score) {
      best = c;
      best_score = score;
    }
  }
  return best;
}

std::vector<std::string> leaf_paths() {
  Scenario s;
  std::vector<std::string> paths;
  for (const scenario_schema::Field& f : scenario_schema::fields(s)) paths.push_back(f.path);
  return paths;
}

// Protobuf names the message type and the unknown field in its message; offer
// the closest field of that type.
std::string with_field_suggestion(const std::string& message) {
  constexpr std::string_view kType = "Message type \"";
  constexpr std::string_view kField = "\" has no field named \"";
  const std::size_t type_end = message.find(kField);
  if (!message.starts_with(kType) || type_end == std::string::npos) return message;
  const std::size_t name_begin = type_end + kField.size();
  const std::size_t name_end = message.find('"', name_begin);
  const pb::Descriptor* type =
      config::Scenario::descriptor()->file()->pool()->FindMessageTypeByName(
          message.substr(kType.size(), type_end - kType.size()));
  if (type == nullptr || name_end == std::string::npos) return message;
  std::vector<std::string> names;
  for (int i = 0; i < type->field_count(); ++i) names.push_back(type->field(i)->name());
  const auto suggestion = closest(message.substr(name_begin, name_end - name_begin), names);
  return suggestion ? message + " Did you mean \"" + *suggestion + "\"?" : message;
}

std::string read_file(const std::string& path) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                             &std::fclose);
  if (!file) {
    throw ConfigError(located(path, {}, "cannot open: " + std::string(std::strerror(errno))));
  }
  // One byte more than allowed tells an oversized file from a full one.
  std::string text(kMaxFileBytes + 1, '\0');
  text.resize(std::fread(text.data(), 1, text.size(), file.get()));
  if (std::ferror(file.get())) {
    throw ConfigError(located(path, {}, "cannot read: " + std::string(std::strerror(errno))));
  }
  if (text.size() > kMaxFileBytes) {
    throw ConfigError(located(path, {}, "file is larger than 1 MiB (1048576 bytes)"));
  }
  return text;
}

// Parses the file at `path` into `message` (recording where each field was
// set, if `locations`); throws ConfigError at the first error, its message
// passed through `explain`.
template <typename Explain>
void parse_text_format_file(const std::string& path, pb::Message& message,
                            pb::TextFormat::ParseInfoTree* locations, Explain&& explain) {
  const std::string text = read_file(path);
  pb::TextFormat::Parser parser;
  FirstErrorCollector errors;
  parser.RecordErrorsTo(&errors);
  if (locations != nullptr) parser.WriteLocationsTo(locations);
  if (!parser.ParseFromString(text, &message)) {
    throw ConfigError(located(path, errors.location(),
                              explain(errors.message().value_or("not valid text format"))));
  }
}

// Where the file sets the first of `paths` that it sets at all.
std::optional<Location> find_location(const pb::TextFormat::ParseInfoTree& tree,
                                      const std::vector<std::string>& paths) {
  for (const std::string& path : paths) {
    const std::vector<const pb::FieldDescriptor*> chain = find_field_path(path);
    const pb::TextFormat::ParseInfoTree* node = &tree;
    for (std::size_t i = 0; node != nullptr && i + 1 < chain.size(); ++i) {
      node = node->GetTreeForNested(chain[i], -1);
    }
    if (node == nullptr || chain.empty()) continue;
    const pb::TextFormat::ParseLocation at = node->GetLocation(chain.back(), -1);
    if (at.line >= 0) return Location{at.line + 1, at.column + 1};
  }
  return std::nullopt;
}

std::string_view trim(std::string_view text) {
  constexpr std::string_view kSpace = " \t";
  const std::size_t begin = text.find_first_not_of(kSpace);
  if (begin == std::string_view::npos) return {};
  return text.substr(begin, text.find_last_not_of(kSpace) - begin + 1);
}

// One PATH=VALUE into `s`, unvalidated.
void assign(Scenario& s, std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos) {
    throw ConfigError(located(kSetSource, {}, std::string(assignment) + ": expected PATH=VALUE"));
  }
  const std::string path(trim(assignment.substr(0, equals)));
  const std::string value(trim(assignment.substr(equals + 1)));
  const std::vector<const pb::FieldDescriptor*> chain = find_field_path(path);
  if (chain.empty()) {
    const auto suggestion = closest(path, leaf_paths());
    throw ConfigError(located(
        kSetSource, {},
        path + ": unknown field" + (suggestion ? " (did you mean " + *suggestion + "?)" : "")));
  }
  const pb::FieldDescriptor* leaf = chain.back();
  if (leaf->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
    throw ConfigError(located(kSetSource, {},
                              path + ": is a group of fields, not a value (set e.g. " +
                                  closest(path + ".", leaf_paths()).value_or(path + ".<field>") +
                                  ")"));
  }
  config::Scenario proto;
  pb::Message* parent = &proto;
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    parent = parent->GetReflection()->MutableMessage(parent, chain[i]);
  }
  if (leaf->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING) {
    parent->GetReflection()->SetString(parent, leaf, value);
  } else {
    pb::TextFormat::Parser parser;
    FirstErrorCollector errors;
    parser.RecordErrorsTo(&errors);
    if (!parser.ParseFieldValueFromString(value, leaf, parent)) {
      throw ConfigError(located(kSetSource, {},
                                path + " = " + value + ": " +
                                    errors.message().value_or("unexpected text after the value")));
    }
  }
  s = from_proto(proto, s);
}

}  // namespace

ConfigError::ConfigError(const std::string& message) : std::runtime_error(one_line(message)) {}

Scenario preset_scenario(std::string_view name) {
  Scenario s;
  if (name == "paper") return s;
  if (name == "paper-calibrated") {
    // docs/model.md §7 "A calibrated configuration": networks adapting 1e5 times
    // faster than the paper's rates, everything else literal.
    s.name = "paper-calibrated";
    s.backstepping.beta_eps = 1e4;
    s.backstepping.beta_alpha = 1e4;
    return s;
  }
  std::string known;
  for (const std::string& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError(
      located("preset", {}, std::string(name) + ": unknown preset (known: " + known + ")"));
}

std::vector<std::string> preset_names() { return {"paper", "paper-calibrated"}; }

void read_text_format_file(const std::string& path, pb::Message& message,
                           pb::TextFormat::ParseInfoTree* locations) {
  parse_text_format_file(path, message, locations, with_field_suggestion);
}

Scenario merge_scenario(const config::Scenario& proto, const Scenario& base,
                        const std::string& source, const pb::TextFormat::ParseInfoTree* locations) {
  Scenario s = from_proto(proto, base);
  if (const auto problem = scenario_schema::find_problem(s)) {
    throw ConfigError(located(source,
                              locations ? find_location(*locations, problem->paths) : std::nullopt,
                              problem->message));
  }
  return s;
}

Scenario load_scenario_file(const std::string& path, const Scenario& base) {
  pb::TextFormat::ParseInfoTree locations;
  config::Scenario proto;
  parse_text_format_file(path, proto, &locations, with_field_suggestion);
  return merge_scenario(proto, base, path, &locations);
}

void apply_override(Scenario& s, std::string_view assignment) {
  apply_overrides(s, {std::string(assignment)});
}

void apply_overrides(Scenario& s, const std::vector<std::string>& assignments) {
  Scenario result = s;  // leaves `s` as it was if any assignment fails
  for (const std::string& assignment : assignments) assign(result, assignment);
  validate(result, kSetSource);
  s = std::move(result);
}

std::string to_text(const Scenario& s) {
  pb::TextFormat::Printer printer;
  printer.SetUseUtf8StringEscaping(true);  // a name in any script prints as written
  std::string text;
  printer.PrintToString(to_proto(s), &text);
  return text;
}

void validate(const Scenario& s, std::string_view source) {
  if (const auto problem = scenario_schema::find_problem(s)) {
    throw ConfigError(located(source, {}, problem->message));
  }
}

}  // namespace ffteleop
