#include "lab/live/link_impairments.hpp"

#include <algorithm>
#include <cmath>

#include "netem/engine/netem_links.hpp"
#include "netem/engine/trace_replay.hpp"

namespace ffteleop {

std::string constant_delay_spec(double delay_s, double period_s) {
  // netem's queue limit (tc's default 1000) must hold every sample in flight,
  // or a long delay would drop what the plain delay line delivers.
  const long long in_flight = std::llround(std::ceil(delay_s / period_s));
  const long long limit = std::max(1000LL, in_flight + in_flight / 4 + 16);  // 25 % margin
  std::string spec = "delay " + netem::format_time(std::llround(delay_s * 1e9));
  if (limit > 1000) spec += " limit " + std::to_string(limit);
  return spec;
}

LinkImpairments link_impairments(const Scenario& scenario,
                                 const std::optional<std::string>& forward,
                                 const std::optional<std::string>& backward) {
  return {netem::parse_direction(forward.value_or(constant_delay_spec(scenario.link.forward_delay_s,
                                                                      scenario.simulation.step_s)),
                                 "--netem-forward"),
          netem::parse_direction(backward.value_or(constant_delay_spec(
                                     scenario.link.backward_delay_s, scenario.simulation.step_s)),
                                 "--netem-backward")};
}

SimulationLinks offline_links(const Scenario& scenario,
                              const std::optional<LinkImpairments>& impairments) {
  if (!impairments) return constant_delay_links(scenario);
  return netem::netem_links(impairments->forward.schedule, impairments->backward.schedule);
}

double worst_forward_delay_s(const LinkImpairments& impairments) {
  std::int64_t worst_ns = 0;
  for (const netem::ScheduleStep& step : impairments.forward.schedule.steps) {
    const netem::ImpairmentSpec& spec = step.spec;
    std::int64_t ns = spec.delay.delay_ns + 4 * spec.delay.jitter_ns;
    if (spec.slot) ns += spec.slot->max_delay_ns;
    if (spec.trace && spec.trace->data) {
      for (const netem::TraceSample& s : spec.trace->data->samples) ns = std::max(ns, s.delay_ns);
    }
    worst_ns = std::max(worst_ns, ns);
  }
  return static_cast<double>(worst_ns) * 1e-9;
}

}  // namespace ffteleop
