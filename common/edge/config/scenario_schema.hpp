// The scenario's schema: every field of ffteleop::Scenario by its path (as
// --print-config prints it), with its allowed range, plus the rules that
// relate fields to each other. One table drives the protobuf conversion
// (scenario_proto.cpp) and validation, so the two cannot disagree on a path.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/core/scenario/scenario.hpp"

namespace ffteleop::scenario_schema {

// Allowed interval of a numeric field. Numeric fields must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
};

using Target = std::variant<double*, int*, std::string*, CommandFilterMode*, WaveGuard*>;

struct Field {
  std::string path;
  Target target;
  Range range;  // unused for strings and enums
};

// The fields of `s` in print order, pointing into `s`.
std::vector<Field> fields(Scenario& s);

// The first rule `s` breaks.
struct Problem {
  // The offending field first, then the fields it was compared with (a file
  // loader points at the first of them that the file sets).
  std::vector<std::string> paths;
  std::string message;  // "<path> = <value>: <reason>"
};
std::optional<Problem> find_problem(const Scenario& s);

// Shortest text that reads back as `value` ("0.001", "1e-05", "nan").
std::string format_number(double value);

}  // namespace ffteleop::scenario_schema
