// A time-varying impairment: specs that take over at given virtual times.
//
//   0s delay 100ms; 10s delay 100ms loss 100%; 11s delay 100ms
//
// Steps are separated by ';' or newlines; each is a time (with a unit: s, ms,
// us or ns; a bare 0 is allowed) and then a spec, which may be empty (no
// impairment). '#' starts a comment to the end of the line. Times are
// strictly increasing and measured on the clock the engine is given: virtual
// time in the simulator, time since start in a relay. Before the first step
// there is no impairment.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netem/engine/impairment_spec.hpp"

namespace ffteleop::netem {

struct ScheduleStep {
  std::int64_t at_ns = 0;
  ImpairmentSpec spec;
  bool operator==(const ScheduleStep&) const = default;
};

struct Schedule {
  std::vector<ScheduleStep> steps;
  bool operator==(const Schedule&) const = default;
};

// Throws SpecError ("netem schedule: step 2, word 1 '5s' (column 18): ...").
Schedule parse_schedule(std::string_view text);

// A spec or a schedule, told apart by the first word (a schedule starts with
// a time, a spec with a keyword): what a command line option wants to accept.
// A plain spec becomes one step at 0.
Schedule parse_impairment(std::string_view text);

// "0us delay 100ms; 10s delay 100ms loss random 100%": reads back equal.
std::string to_string(const Schedule& schedule);

}  // namespace ffteleop::netem
