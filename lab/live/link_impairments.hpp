// The master–slave link of a run: the scenario's constant delays, or the netem
// impairment engine per direction (--netem-forward/--netem-backward), offline
// (ffteleop sim) and live (ffteleop run puts ffteleop-netem in between) alike.
#pragma once

#include <optional>
#include <string>

#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/simulator.hpp"
#include "netem/relay/relay_config.hpp"

namespace ffteleop {

struct LinkImpairments {
  netem::DirectionImpairment forward;   // master → slave (commands)
  netem::DirectionImpairment backward;  // slave → master (states)
};

// "delay 100ms" for a scenario link delay of 0.1 s; with a `limit` above
// netem's default 1000 when more samples than that, one per period_s, are in
// flight at once (2 s at 1 kHz: "delay 2s limit 2516").
std::string constant_delay_spec(double delay_s, double period_s);

// The given specs; a direction left out gets its constant scenario delay.
// Throws ConfigError naming the option on a bad spec.
LinkImpairments link_impairments(const Scenario& scenario,
                                 const std::optional<std::string>& forward,
                                 const std::optional<std::string>& backward);

// Fresh links for one offline run: through the engine with `impairments`,
// else the scenario's constant delays.
SimulationLinks offline_links(const Scenario& scenario,
                              const std::optional<LinkImpairments>& impairments);

// The longest delay a forward spec can give a command, for how long a master
// must run to drive the slave to the scenario's end: delay + 4 × jitter for
// unbounded distributions, or the trace's largest, over every schedule step.
double worst_forward_delay_s(const LinkImpairments& impairments);

}  // namespace ffteleop
