// Reads an impairment spec written in tc-netem's words (README.md in this
// directory has the grammar and every error message's form).
//
//   parse_spec("delay 100ms 10ms 25% distribution normal loss 1% 25%")
//
// Throws SpecError naming the offending word, its position and its column.
// The empty spec is allowed and means no impairment.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "netem/engine/impairment_spec.hpp"
#include "netem/engine/spec_error.hpp"
#include "netem/engine/spec_words.hpp"

namespace ffteleop::netem {

ImpairmentSpec parse_spec(std::string_view text);

// The same on words already split, with `context` saying how errors name them
// (parse_schedule() uses it for each step).
ImpairmentSpec parse_spec_words(const std::vector<Word>& words, const SpecContext& context);

// A time word as the spec reads it: a number with an optional unit (s, sec,
// secs, ms, msec, msecs, us, usec, usecs, ns, nsec, nsecs, any case), a bare
// number counting `bare_unit_ns` (refused if that is nullopt). nullopt if the
// word is not such a time; negative times are returned for the caller to refuse.
std::optional<double> parse_time_ns(std::string_view word, std::optional<double> bare_unit_ns);

}  // namespace ffteleop::netem
