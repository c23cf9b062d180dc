// Scenario configuration edge: presets, protobuf text-format files
// (idl/scenario.proto), --set overrides, --print-config output, validation.
//
// A program builds its scenario in layers, validating after each:
//   Scenario s = preset_scenario("paper");
//   s = load_scenario_file(config_path, s);
//   apply_overrides(s, set_assignments);
#pragma once

#include <google/protobuf/text_format.h>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

namespace config {
class Scenario;
}

// A bad configuration. The message is one line:
//   <source>[:<line>:<column>]: <field path> = <value>: <reason>
// where source is a file path, "--set" or "preset", and line and column are
// 1-based and present when the error is in a file.
class ConfigError : public std::runtime_error {
 public:
  // Control characters in `message` are escaped to keep it on one line.
  explicit ConfigError(const std::string& message);
};

// "paper" (the reference configuration, Scenario's defaults) or
// "paper-calibrated" (docs/model.md §7: βε = βα = 1e4, all else literal).
Scenario preset_scenario(std::string_view name);
std::vector<std::string> preset_names();

// Merges the text-format file at `path` over `base` (fields the file leaves out
// keep base's values; an empty file gives base) and validates the result. A
// field may appear once per file. Files over 1 MiB are refused.
Scenario load_scenario_file(const std::string& path, const Scenario& base);

// Parses the text-format file at `path` (at most 1 MiB) into `message`, for
// the other configuration files (netem's, experiments'). Throws ConfigError
// "<path>:<line>:<column>: <reason>".
// With `locations`, records where each field was set, for errors found later
// (see merge_scenario). An unknown field gets the closest known one suggested.
void read_text_format_file(const std::string& path, google::protobuf::Message& message,
                           google::protobuf::TextFormat::ParseInfoTree* locations = nullptr);

// `base` with the fields `proto` sets, validated: for a scenario embedded in
// another file (an experiment's `scenario`). A problem is reported as
// "<source>:<line>:<column>: ..." through `locations`, that message's subtree
// of the file's ParseInfoTree (may be null: no line and column).
Scenario merge_scenario(const config::Scenario& proto, const Scenario& base,
                        const std::string& source,
                        const google::protobuf::TextFormat::ParseInfoTree* locations);

// Applies one "PATH=VALUE" (PATH as to_text() prints it, e.g.
// "environment.wall_stiffness_n_per_m=120", "command_filter.mode=EXACT";
// a string VALUE is taken verbatim, without quotes), then validates.
void apply_override(Scenario& s, std::string_view assignment);

// Applies every assignment in order, then validates once, so that related
// fields can be changed together (e.g. p_min and p_max past each other).
void apply_overrides(Scenario& s, const std::vector<std::string>& assignments);

// Every field in text format, one per line ("--print-config"). Reads back
// exactly through load_scenario_file().
std::string to_text(const Scenario& s);

// Throws ConfigError, prefixed by `source`, naming the first field that is out
// of range (the rules are in scenario_schema.cpp and idl/scenario.proto).
void validate(const Scenario& s, std::string_view source);

}  // namespace ffteleop
