#include "lab/tune/tune_spec.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <variant>

#include "common/core/control/controller_registry.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/config/scenario_schema.hpp"
#include "idl/experiment.pb.h"
#include "lab/live/link_impairments.hpp"
#include "lab/sweep/file_locations.hpp"
#include "lab/tune/tune_search.hpp"

namespace ffteleop {

namespace {

constexpr int kMaxParams = 20;
constexpr int kMaxBudget = 1'000'000;

[[noreturn]] void fail(const std::string& where, const std::string& message) {
  throw ConfigError(where + ": " + message);
}

std::string num(double v) { return format_axis_value(v); }

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool is_objective_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] < 'a' || name[0] > 'z') return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::string strip_set(const std::string& message) {
  const std::string prefix = "--set: ";
  return message.starts_with(prefix) ? message.substr(prefix.size()) : message;
}

// The field at `path` in `s`: its schema entry, or nullopt.
std::optional<scenario_schema::Field> field_at(Scenario& s, const std::string& path) {
  for (const scenario_schema::Field& f : scenario_schema::fields(s)) {
    if (f.path == path) return f;
  }
  return std::nullopt;
}

void check_controller(const Experiment& e, const std::string& name, const std::string& where,
                      const std::string& what) {
  if (std::find(e.controllers.begin(), e.controllers.end(), name) == e.controllers.end()) {
    fail(where, what + " = \"" + name + "\": not one of the file's controllers (" +
                    joined(e.controllers) + ")");
  }
}

void check_metric(const std::string& name, const std::string& where, const std::string& what) {
  if (!tune::is_metric_name(name)) {
    fail(where, what + " = \"" + name +
                    "\": unknown metric (known: " + joined(tune::metric_names()) + ")");
  }
}

}  // namespace

TuneExperiment load_tune(const std::string& path) {
  TuneExperiment t;
  t.experiment = load_experiment(path);
  const Experiment& e = t.experiment;
  config::Experiment proto;
  FileLocations where(path, config::Experiment::descriptor());
  read_text_format_file(path, proto, where.tree());
  if (!proto.has_tune()) {
    fail(path, "tune: no tune section (docs/tuning.md; `ffteleop sweep` runs a file without one)");
  }
  const config::Tune& tune = proto.tune();
  if (proto.axis_size() > 0) {
    fail(where.at({{"axis", 0}}),
         "axis: a tune file has no axis (the tune section's params are what varies)");
  }
  if (proto.point_size() > 0) {
    fail(where.at({{"point", 0}}),
         "point: a tune file has no point list (the search makes its points)");
  }
  t.spec.controllers = e.controllers;
  const auto at = [&](const char* field, int i, const char* sub = nullptr) {
    if (sub == nullptr) return where.at({{"tune", -1}, {field, i}});
    return where.at({{"tune", -1}, {field, i}, {sub, -1}});
  };

  // Parameters.
  if (tune.param_size() == 0) fail(where.at({{"tune", -1}}), "tune: no param");
  if (tune.param_size() > kMaxParams) {
    fail(at("param", kMaxParams), "tune param: at most " + std::to_string(kMaxParams));
  }
  std::set<std::string> seen;
  for (int i = 0; i < tune.param_size(); ++i) {
    const config::TuneParam& p = tune.param(i);
    tune::Param param;
    param.path = p.path();
    param.where = at("param", i);
    const std::string what = "tune param " + (p.path().empty() ? "(no path)" : p.path());
    Scenario base = e.scenario;
    const auto field = field_at(base, p.path());
    if (!field) {
      fail(at("param", i, "path"),
           "tune param path = \"" + p.path() + "\": no such scenario field (see --print-config)");
    }
    const bool is_int = std::holds_alternative<int*>(field->target);
    if (!is_int && !std::holds_alternative<double*>(field->target)) {
      fail(at("param", i, "path"), "tune param path = \"" + p.path() + "\": not a number field");
    }
    if (!seen.insert(p.path()).second) {
      fail(at("param", i, "path"), "tune param path = \"" + p.path() + "\": given twice");
    }
    param.base = is_int ? static_cast<double>(*std::get<int*>(field->target))
                        : *std::get<double*>(field->target);
    if (!p.has_from() || !p.has_to()) fail(param.where, what + ": needs from and to");
    param.from = p.from();
    param.to = p.to();
    param.scale = p.scale() == config::TuneParam::LOG ? tune::Scale::kLog : tune::Scale::kLinear;
    param.integer = is_int || p.integer();
    for (const auto& [name, value] : {std::pair{"from", param.from}, std::pair{"to", param.to}}) {
      const std::string loc = at("param", i, name);
      if (!std::isfinite(value)) fail(loc, what + " " + name + ": must be finite");
      if (param.integer && value != std::round(value)) {
        fail(loc, what + " " + name + " = " + num(value) + ": must be a whole number (" +
                      (is_int ? "an integer field" : "integer: true") + ")");
      }
      Scenario probe = e.scenario;
      try {
        apply_override(probe, p.path() + "=" + num(value));
      } catch (const ConfigError& error) {
        // "backstepping.g1 = 0: must be > 0" -> "must be > 0" after our own "from = 0".
        std::string reason = strip_set(error.what());
        const std::size_t colon = reason.find(": ");
        if (reason.starts_with(p.path() + " = ") && colon != std::string::npos) {
          reason = reason.substr(colon + 2);
        }
        fail(loc, what + " " + name + " = " + num(value) + ": " + reason);
      }
    }
    if (param.from >= param.to) {
      fail(at("param", i, "to"),
           what + " to = " + num(param.to) + ": must be above from = " + num(param.from));
    }
    if (param.scale == tune::Scale::kLog && param.from <= 0) {
      fail(at("param", i, "from"),
           what + " from = " + num(param.from) + ": scale LOG needs from > 0");
    }
    for (int j = 0; j < p.controllers_size(); ++j) {
      const std::string loc = where.at({{"tune", -1}, {"param", i}, {"controllers", j}});
      check_controller(e, p.controllers(j), loc, what + " controllers");
      if (std::count(param.controllers.begin(), param.controllers.end(), p.controllers(j)) > 0) {
        fail(loc, what + " controllers = \"" + p.controllers(j) + "\": given twice");
      }
      param.controllers.push_back(p.controllers(j));
    }
    t.spec.params.push_back(std::move(param));
  }

  // Objectives.
  if (tune.objective_size() == 0) {
    fail(where.at({{"tune", -1}}), "tune objective: none given (one or two)");
  }
  if (tune.objective_size() > 2) {
    fail(at("objective", 2), "tune objective: at most two");
  }
  double weights = 0.0;
  for (int i = 0; i < tune.objective_size(); ++i) {
    const config::TuneObjective& o = tune.objective(i);
    tune::Objective objective;
    objective.name = o.has_name() ? o.name() : "objective" + std::to_string(i + 1);
    const std::string what = "tune objective " + objective.name;
    if (!is_objective_name(objective.name)) {
      fail(at("objective", i, "name"),
           "tune objective name = \"" + objective.name +
               "\": a lower-case letter, then lower-case letters, digits and '_' (at most 64)");
    }
    for (const tune::Objective& other : t.spec.objectives) {
      if (other.name == objective.name) {
        fail(at("objective", i, "name"),
             "tune objective name = \"" + objective.name + "\": given twice");
      }
    }
    objective.claims_distance = o.claims_distance();
    if (!objective.claims_distance && o.term_size() == 0) {
      fail(at("objective", i), what + ": empty (give claims_distance: true or a term)");
    }
    if (objective.claims_distance) {
      for (const char* role : {"A", "B", "C"}) {
        const ControllerEntry* entry = controller_for_role(role);
        if (entry == nullptr || std::find(e.controllers.begin(), e.controllers.end(),
                                          std::string(entry->name)) == e.controllers.end()) {
          fail(at("objective", i, "claims_distance"),
               what + " claims_distance = true: needs the controllers playing the paper's roles (" +
                   claim_roles_text() + ") in `controllers`");
        }
      }
    }
    objective.weight = o.has_weight() ? o.weight() : (i == 0 ? 1.0 : 0.0);
    if (!std::isfinite(objective.weight) || objective.weight < 0) {
      fail(at("objective", i, "weight"),
           what + " weight = " + num(objective.weight) + ": must be finite and >= 0");
    }
    weights += objective.weight;
    for (int j = 0; j < o.term_size(); ++j) {
      const config::TuneTerm& term = o.term(j);
      const auto term_at = [&](const char* field) {
        return where.at({{"tune", -1}, {"objective", i}, {"term", j}, {field, -1}});
      };
      tune::Term parsed;
      parsed.metric = term.metric();
      check_metric(term.metric(), term_at("metric"), what + " term metric");
      if (term.has_controller()) {
        check_controller(e, term.controller(), term_at("controller"), what + " term controller");
        parsed.controller = term.controller();
      }
      parsed.weight = term.has_weight() ? term.weight() : 1.0;
      if (!std::isfinite(parsed.weight) || parsed.weight == 0.0) {
        fail(term_at("weight"),
             what + " term weight = " + num(parsed.weight) + ": must be finite and non-zero");
      }
      if (term.has_target()) {
        if (!std::isfinite(term.target()))
          fail(term_at("target"), what + " term target: must be finite");
        parsed.target = term.target();
      }
      if (term.has_missing()) {
        if (!std::isfinite(term.missing())) {
          fail(term_at("missing"), what + " term missing: must be finite");
        }
        parsed.missing = term.missing();
      }
      objective.terms.push_back(parsed);
    }
    t.spec.objectives.push_back(std::move(objective));
  }
  if (weights <= 0) {
    fail(at("objective", 0, "weight"), "tune objective weight: at least one must be > 0");
  }

  // Constraints.
  for (int i = 0; i < tune.constraint_size(); ++i) {
    const config::TuneConstraint& c = tune.constraint(i);
    tune::Constraint parsed;
    parsed.metric = c.metric();
    check_metric(c.metric(), at("constraint", i, "metric"), "tune constraint metric");
    const std::string what = "tune constraint " + c.metric();
    if (c.has_controller()) {
      check_controller(e, c.controller(), at("constraint", i, "controller"), what + " controller");
      parsed.controller = c.controller();
    }
    if (!c.has_max() && !c.has_min()) fail(at("constraint", i), what + ": needs max and/or min");
    if (c.has_max()) {
      if (!std::isfinite(c.max())) fail(at("constraint", i, "max"), what + " max: must be finite");
      parsed.max = c.max();
    }
    if (c.has_min()) {
      if (!std::isfinite(c.min())) fail(at("constraint", i, "min"), what + " min: must be finite");
      parsed.min = c.min();
    }
    if (parsed.max && parsed.min && *parsed.min > *parsed.max) {
      fail(at("constraint", i, "min"),
           what + " min = " + num(*parsed.min) + ": must not be above max = " + num(*parsed.max));
    }
    t.spec.constraints.push_back(parsed);
  }

  // The search.
  const config::TuneSearch& s = tune.search();
  tune::SearchSettings& settings = t.spec.search;
  const auto search_at = [&](const char* field) {
    return where.at({{"tune", -1}, {"search", -1}, {field, -1}});
  };
  const auto algorithm = [&](const char* field, const std::string& value,
                             const std::vector<std::string>& known) {
    if (value == "none" || std::find(known.begin(), known.end(), value) != known.end()) {
      return value;
    }
    fail(search_at(field), std::string("tune search ") + field + " = \"" + value +
                               "\": unknown NLopt algorithm here (known: " + joined(known) +
                               ", none)");
  };
  if (s.has_global()) settings.global = algorithm("global", s.global(), tune::global_algorithms());
  if (s.has_local()) settings.local = algorithm("local", s.local(), tune::local_algorithms());
  if (settings.global == "none" && settings.local == "none") {
    fail(search_at("local"), "tune search: global and local are both none: nothing would search");
  }
  const auto count = [&](const char* field, bool has, int value, int lo, int hi, int& out) {
    if (!has) return;
    if (value < lo || value > hi) {
      fail(search_at(field), std::string("tune search ") + field + " = " + std::to_string(value) +
                                 ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "]");
    }
    out = value;
  };
  count("starts", s.has_starts(), s.starts(), 1, 64, settings.starts);
  count("global_evaluations", s.has_global_evaluations(), s.global_evaluations(), 1, kMaxBudget,
        settings.global_evaluations);
  count("local_evaluations", s.has_local_evaluations(), s.local_evaluations(), 1, kMaxBudget,
        settings.local_evaluations);
  count("global_lanes", s.has_global_lanes(), s.global_lanes(), 1, 64, settings.global_lanes);
  if (s.has_seed()) settings.seed = s.seed();
  if (s.has_tolerance()) {
    if (!std::isfinite(s.tolerance()) || s.tolerance() <= 0 || s.tolerance() >= 1) {
      fail(search_at("tolerance"),
           "tune search tolerance = " + num(s.tolerance()) + ": must be in (0, 1)");
    }
    settings.tolerance = s.tolerance();
  }
  return t;
}

ExplicitPoint tune_explicit_point(const TuneExperiment& t, const std::string& controller,
                                  const std::vector<double>& values) {
  ExplicitPoint x;
  x.controller = controller;
  for (std::size_t i = 0; i < t.spec.params.size(); ++i) {
    if (t.spec.params[i].applies_to(controller)) {
      x.sets.emplace_back(t.spec.params[i].path, values.at(i));
    }
  }
  return x;
}

SweepPoint tune_point(const TuneExperiment& t, const std::string& controller,
                      const std::vector<double>& values) {
  const Experiment& e = t.experiment;
  SweepPoint p;
  p.controller = controller;
  p.scenario = e.scenario;
  p.key = controller;
  std::vector<std::string> assignments;
  for (std::size_t i = 0; i < t.spec.params.size(); ++i) {
    const tune::Param& param = t.spec.params[i];
    if (!param.applies_to(controller)) continue;
    const std::string text = format_axis_value(values.at(i));
    assignments.push_back(param.path + "=" + text);
    p.key += "|" + param.path + "=" + text;
  }
  try {
    apply_overrides(p.scenario, assignments);
  } catch (const ConfigError& error) {
    throw ConfigError(strip_set(error.what()));
  }
  if (e.forward || e.backward) {
    try {
      p.link = link_impairments(p.scenario, e.forward, e.backward);
    } catch (const ConfigError& error) {
      throw ConfigError(std::string("impairments: ") + error.what());
    }
  }
  p.digest = point_digest(p.key, p.scenario, p.link, e.divergence_speed_mps);
  return p;
}

std::string describe_values(const std::vector<tune::Param>& params,
                            const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < params.size() && i < values.size(); ++i) {
    out += (out.empty() ? "" : ", ") + params[i].path + "=" + format_axis_value(values[i]);
  }
  return out;
}

}  // namespace ffteleop
