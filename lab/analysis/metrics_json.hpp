// The metrics of docs/model.md §8 as one JSON object (docs/interfaces.md "Results").
#pragma once

#include <string>

#include "common/core/metrics/metrics.hpp"

namespace ffteleop {

// `text` as a JSON string literal, quotes included (control characters as \uXXXX).
std::string json_string(const std::string& text);

// `controller`: its registry name (or, from a recording, the name it stores).
std::string metrics_to_json(const std::string& controller, const std::string& scenario_name,
                            const Metrics& metrics);

}  // namespace ffteleop
