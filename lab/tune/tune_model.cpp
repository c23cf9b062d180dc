#include "lab/tune/tune_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "common/core/control/controller_registry.hpp"

namespace ffteleop::tune {

bool Param::applies_to(const std::string& controller) const {
  return controllers.empty() ||
         std::find(controllers.begin(), controllers.end(), controller) != controllers.end();
}

double round_significant(double value) {
  if (!std::isfinite(value) || value == 0.0) return value;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", value);
  return std::strtod(buf, nullptr);
}

double to_value(const Param& p, double u) {
  u = std::clamp(std::isfinite(u) ? u : 0.0, 0.0, 1.0);
  double v =
      p.scale == Scale::kLog ? p.from * std::pow(p.to / p.from, u) : p.from + u * (p.to - p.from);
  v = p.integer ? std::round(v) : round_significant(v);
  return std::clamp(v, p.from, p.to);
}

double to_unit(const Param& p, double value) {
  double u = 0.0;
  if (p.scale == Scale::kLog) {
    u = value > 0 ? std::log(value / p.from) / std::log(p.to / p.from) : 0.0;
  } else {
    u = (value - p.from) / (p.to - p.from);
  }
  return std::clamp(std::isfinite(u) ? u : 0.0, 0.0, 1.0);
}

std::vector<double> to_values(const std::vector<Param>& params, const std::vector<double>& u) {
  std::vector<double> out;
  for (std::size_t i = 0; i < params.size(); ++i) out.push_back(to_value(params[i], u.at(i)));
  return out;
}

std::vector<double> to_units(const std::vector<Param>& params, const std::vector<double>& values) {
  std::vector<double> out;
  for (std::size_t i = 0; i < params.size(); ++i) out.push_back(to_unit(params[i], values.at(i)));
  return out;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = {"rise_time_s",
                                                 "puncture_time_s",
                                                 "contact_time_s",
                                                 "max_velocity_after_puncture_mps",
                                                 "puncture_overshoot_mps",
                                                 "impact_force_n",
                                                 "peak_contact_force_n",
                                                 "collision_settling_s",
                                                 "collision_settling_20_s",
                                                 "final_measured_force_n",
                                                 "control_tv_n",
                                                 "max_abs_fc_dot_nps",
                                                 "max_abs_fc_n",
                                                 "max_abs_velocity_mps",
                                                 "duration_s",
                                                 "force_error_rms_n",
                                                 "contact_force_error_rms_n",
                                                 "max_abs_position_drift_m",
                                                 "dissipated_energy_j"};
  return names;
}

bool is_metric_name(const std::string& name) {
  const auto& names = metric_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::optional<double> metric_value(const Metrics& m, const std::string& name) {
  std::optional<double> v;
  if (name == "rise_time_s") v = m.rise_time_s;
  if (name == "puncture_time_s") v = m.puncture_time_s;
  if (name == "contact_time_s") v = m.contact_time_s;
  if (name == "max_velocity_after_puncture_mps") v = m.max_velocity_after_puncture_mps;
  if (name == "puncture_overshoot_mps") v = m.puncture_overshoot_mps;
  if (name == "impact_force_n") v = m.impact_force_n;
  if (name == "peak_contact_force_n") v = m.peak_contact_force_n;
  if (name == "collision_settling_s") v = m.collision_settling_s;
  if (name == "collision_settling_20_s") v = m.collision_settling_20_s;
  if (name == "final_measured_force_n") v = m.final_measured_force_n;
  if (name == "control_tv_n") v = m.control_tv_n;
  if (name == "max_abs_fc_dot_nps") v = m.max_abs_fc_dot_nps;
  if (name == "max_abs_fc_n") v = m.max_abs_fc_n;
  if (name == "max_abs_velocity_mps") v = m.max_abs_velocity_mps;
  if (name == "duration_s") v = m.duration_s;
  if (name == "force_error_rms_n") v = m.force_error_rms_n;
  if (name == "contact_force_error_rms_n") v = m.contact_force_error_rms_n;
  if (name == "max_abs_position_drift_m") v = m.max_abs_position_drift_m;
  if (name == "dissipated_energy_j") v = m.dissipated_energy_j;
  if (v && !std::isfinite(*v)) v.reset();
  return v;
}

std::vector<ClaimDistance> claim_distances(const ControllerMetrics& m) {
  std::vector<ClaimDistance> out;
  const auto rise_of = [&](const char* role) -> std::optional<double> {
    const ControllerEntry* e = controller_for_role(role);
    const Metrics* found = e ? m.find(e->name) : nullptr;
    return found ? found->rise_time_s : std::nullopt;
  };
  for (const ClaimCheck& c : check_claims(m)) {
    ClaimDistance d;
    d.claim = c.claim;
    if (c.metric == "rise_time_s") {
      // C's rise time against 1.5 s, plus how much slower than the faster baseline.
      const auto a = rise_of("A"), b = rise_of("B"), t = rise_of("C");
      if (a && b && t && c.verdict != ClaimVerdict::kUndefined) {
        d.distance = std::abs(*t - c.paper_value) / c.paper_value +
                     std::max(0.0, *t - std::min(*a, *b)) / c.paper_value;
      } else {
        d.missing = true;
      }
    } else if (c.measured) {
      d.distance = c.metric == "control_tv_n" ? std::max(0.0, *c.measured - c.paper_value)
                                              : std::abs(*c.measured - c.paper_value);
    } else if (c.metric == "collision_settling_s" && c.verdict == ClaimVerdict::kDirectionOnly) {
      // C settles, the baseline never does: as if the ratio were 0.
      d.distance = c.paper_value;
    } else {
      d.missing = true;
    }
    if (d.missing) d.distance = kMissingClaimPenalty;
    out.push_back(d);
  }
  return out;
}

double claims_distance(const ControllerMetrics& m) {
  double sum = 0.0;
  for (const ClaimDistance& d : claim_distances(m)) sum += d.distance;
  return sum;
}

namespace {

double one_term(const Term& t, const Metrics& m) {
  std::optional<double> v = metric_value(m, t.metric);
  if (!v && t.missing) v = *t.missing;
  if (!v) return kMissingTermPenalty * std::abs(t.weight);
  return t.target ? t.weight * (*v - *t.target) * (*v - *t.target) : t.weight * *v;
}

}  // namespace

double term_value(const Term& term, const std::vector<RunResult>& runs) {
  double sum = 0.0;
  std::size_t count = 0;
  for (const RunResult& r : runs) {
    if (term.controller && r.controller != *term.controller) continue;
    sum += one_term(term, r.metrics);
    ++count;
  }
  return count == 0 ? kMissingTermPenalty * std::abs(term.weight)
                    : sum / static_cast<double>(count);
}

double objective_value(const Objective& objective, const std::vector<RunResult>& runs) {
  double value = 0.0;
  if (objective.claims_distance) {
    ControllerMetrics m;
    for (const RunResult& r : runs) m.put(r.controller, r.metrics);
    value += claims_distance(m);
  }
  for (const Term& t : objective.terms) value += term_value(t, runs);
  return value;
}

Score score(const TuneSpec& spec, const std::vector<RunResult>& runs) {
  Score s;
  for (const Objective& o : spec.objectives) s.objectives.push_back(objective_value(o, runs));
  const auto note = [&](const std::string& text) { s.why += (s.why.empty() ? "" : "; ") + text; };
  for (const RunResult& r : runs) {
    if (r.diverged) {
      s.violation += 1.0;
      note(r.controller + " diverged");
    }
  }
  for (const Constraint& c : spec.constraints) {
    for (const RunResult& r : runs) {
      if (c.controller && r.controller != *c.controller) continue;
      const std::optional<double> v = metric_value(r.metrics, c.metric);
      if (!v) {
        s.violation += 1.0;
        note(r.controller + " has no " + c.metric);
        continue;
      }
      const auto relative = [](double excess, double bound) {
        return std::min(kMaxViolation, excess / std::max(std::abs(bound), 1e-12));
      };
      if (c.max && *v > *c.max) {
        s.violation += relative(*v - *c.max, *c.max);
        note(r.controller + " " + c.metric + " above its max");
      }
      if (c.min && *v < *c.min) {
        s.violation += relative(*c.min - *v, *c.min);
        note(r.controller + " " + c.metric + " below its min");
      }
    }
  }
  double value = 0.0;
  for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
    value += spec.objectives[i].weight == 0.0 ? 0.0 : spec.objectives[i].weight * s.objectives[i];
  }
  if (!std::isfinite(value)) {
    s.violation += 1.0;
    note("the objective is not finite");
  }
  s.feasible = s.violation == 0.0;
  s.value = s.feasible ? value : kInfeasiblePenalty * (1.0 + s.violation);
  return s;
}

Score invalid_score(const TuneSpec& spec, const std::string& why) {
  Score s;
  s.objectives.assign(spec.objectives.size(), std::numeric_limits<double>::quiet_NaN());
  s.valid = false;
  s.feasible = false;
  s.value = kInvalidPenalty;
  s.why = why;
  return s;
}

std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& points) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].size() >= 2 && std::isfinite(points[i][0]) && std::isfinite(points[i][1])) {
      order.push_back(i);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return points[a][0] != points[b][0] ? points[a][0] < points[b][0] : points[a][1] < points[b][1];
  });
  // Sweep by f₁: a point is on the front when its f₂ is below every earlier one's.
  std::vector<std::size_t> front;
  double best_second = std::numeric_limits<double>::infinity();
  for (const std::size_t i : order) {
    if (points[i][1] < best_second) {
      front.push_back(i);
      best_second = points[i][1];
    }
  }
  return front;
}

std::vector<SensitivityPoint> sensitivity_points(const std::vector<Param>& params,
                                                 const std::vector<double>& best) {
  std::vector<SensitivityPoint> out;
  for (std::size_t i = 0; i < params.size(); ++i) {
    for (const double factor : {0.9, 1.1}) {
      SensitivityPoint s;
      s.param = i;
      s.factor = factor;
      double v = best.at(i) * factor;
      if (params[i].integer) v = std::round(v);
      v = round_significant(v);
      const double clamped = std::clamp(v, params[i].from, params[i].to);
      s.clamped = clamped != v;
      s.value = clamped;
      s.values = best;
      s.values[i] = clamped;
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<std::size_t> distinct_best(const std::vector<std::vector<double>>& units,
                                       const std::vector<double>& values, std::size_t count,
                                       double min_distance) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<std::size_t> chosen;
  for (const std::size_t i : order) {
    if (chosen.size() >= count) break;
    bool far = true;
    for (const std::size_t j : chosen) {
      double d = 0.0;
      for (std::size_t k = 0; k < units[i].size(); ++k) {
        d = std::max(d, std::abs(units[i][k] - units[j][k]));
      }
      far = far && d >= min_distance;
    }
    if (far) chosen.push_back(i);
  }
  return chosen;
}

}  // namespace ffteleop::tune
