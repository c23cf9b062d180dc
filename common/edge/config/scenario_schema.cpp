#include "common/edge/config/scenario_schema.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <string_view>

#include "common/core/link/link_layers.hpp"
#include "common/core/master/master_controller.hpp"

namespace ffteleop::scenario_schema {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr Range kAny{};
constexpr Range kPositive{.lo = 0.0, .lo_open = true};
constexpr Range kNonNegative{.lo = 0.0};
constexpr Range kDelay{.lo = 0.0, .hi = 10.0};
constexpr Range kStep{.lo = 0.0, .hi = 0.1, .lo_open = true};
constexpr Range kDuration{.lo = 0.0, .hi = 1e5, .lo_open = true};
constexpr Range kRbfCount{.lo = 1.0, .hi = 1000.0};

// Bounds the work and memory of one network per step, far above the paper's 63.
constexpr int kMaxRbfCentres = 100000;

// Axis names, in the order of RbfLatticeParams::axes (see scenario.proto).
constexpr std::array<std::string_view, 3> kRbfEpsAxes = {"position_m", "desired_force_n",
                                                         "sliding_variable_mps"};
constexpr std::array<std::string_view, 3> kRbfAlphaAxes = {"position_m", "velocity_mps",
                                                           "control_force_n"};

void add_lattice(std::vector<Field>& out, const std::string& prefix, RbfLatticeParams& lattice,
                 const std::array<std::string_view, 3>& axis_names) {
  for (std::size_t i = 0; i < axis_names.size(); ++i) {
    const std::string axis = prefix + "." + std::string(axis_names[i]) + ".";
    out.push_back({axis + "min", &lattice.axes[i].min, kAny});
    out.push_back({axis + "max", &lattice.axes[i].max, kAny});
    out.push_back({axis + "count", &lattice.axes[i].count, kRbfCount});
  }
}

std::string describe(const Range& r) {
  const bool has_lo = r.lo > -kInf;
  const bool has_hi = r.hi < kInf;
  if (has_lo && has_hi) {
    return "must be in " + std::string(r.lo_open ? "(" : "[") + format_number(r.lo) + ", " +
           format_number(r.hi) + (r.hi_open ? ")" : "]");
  }
  if (has_lo) return std::string("must be ") + (r.lo_open ? "> " : ">= ") + format_number(r.lo);
  return std::string("must be ") + (r.hi_open ? "< " : "<= ") + format_number(r.hi);
}

bool in_range(double v, const Range& r) {
  return (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
}

// Quoted as in text format; ConfigError escapes control characters.
std::string quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::optional<Problem> check_field(const Field& f) {
  auto problem = [&f](const std::string& value, const std::string& reason) {
    return Problem{{f.path}, f.path + " = " + value + ": " + reason};
  };
  if (const auto* d = std::get_if<double*>(&f.target)) {
    const double v = **d;
    if (!std::isfinite(v)) return problem(format_number(v), "must be finite");
    if (!in_range(v, f.range)) return problem(format_number(v), describe(f.range));
  } else if (const auto* i = std::get_if<int*>(&f.target)) {
    if (!in_range(**i, f.range)) return problem(std::to_string(**i), describe(f.range));
  } else if (const auto* m = std::get_if<CommandFilterMode*>(&f.target)) {
    if (**m != CommandFilterMode::kFiltered && **m != CommandFilterMode::kExact) {
      return problem(std::to_string(static_cast<int>(**m)), "must be FILTERED or EXACT");
    }
  } else if (const auto* g = std::get_if<WaveGuard*>(&f.target)) {
    if (**g != WaveGuard::kEnergy && **g != WaveGuard::kNone) {
      return problem(std::to_string(static_cast<int>(**g)), "must be ENERGY or NONE");
    }
  } else {
    const std::string& text = *std::get<std::string*>(f.target);
    if (text.empty()) return problem(quote(text), "must not be empty");
    for (const char c : text) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        return problem(quote(text), "must not contain control characters");
      }
    }
  }
  return std::nullopt;
}

// `path` = `value` must be below `bound_path` = `bound` (strictly unless `or_equal`).
std::optional<Problem> check_below(const std::string& path, double value,
                                   const std::string& bound_path, double bound, bool or_equal) {
  if (or_equal ? value <= bound : value < bound) return std::nullopt;
  return Problem{{path, bound_path},
                 path + " = " + format_number(value) + ": must be " + (or_equal ? "<= " : "< ") +
                     bound_path + " (" + format_number(bound) + ")"};
}

std::optional<Problem> check_lattice(const std::string& prefix, const RbfLatticeParams& lattice,
                                     const std::array<std::string_view, 3>& axis_names) {
  double centres = 1.0;
  std::string shape;
  for (std::size_t i = 0; i < axis_names.size(); ++i) {
    const RbfAxisParams& axis = lattice.axes[i];
    const std::string path = prefix + "." + std::string(axis_names[i]) + ".";
    if (auto p = check_below(path + "min", axis.min, path + "max", axis.max, false)) return p;
    centres *= axis.count;
    shape += (i == 0 ? "" : " x ") + std::to_string(axis.count);
  }
  if (centres <= kMaxRbfCentres) return std::nullopt;
  std::vector<std::string> paths;
  for (const std::string_view name : axis_names) {
    paths.push_back(prefix + "." + std::string(name) + ".count");
  }
  return Problem{paths, prefix + " = " + shape + " centres: must be at most " +
                            std::to_string(kMaxRbfCentres)};
}

// `path` = `name` must be registered in `registry`.
template <class Entry>
std::optional<Problem> check_registered(const std::string& path, const std::string& name,
                                        const Registry<Entry>& registry) {
  if (registry.find(name) != nullptr) return std::nullopt;
  return Problem{{path}, path + " = " + quote(name) + ": " + registry.unknown_name_message(name)};
}

std::optional<Problem> check_relations(const Scenario& s) {
  if (auto p = check_registered("passivity.method", s.passivity.method, link_layers())) return p;
  if (auto p = check_registered("master.controller", s.master.controller, master_controllers())) {
    return p;
  }
  if (auto p = check_below("simulation.step_s", s.simulation.step_s, "simulation.duration_s",
                           s.simulation.duration_s, true)) {
    return p;
  }
  if (auto p = check_below("environment.tissue_depth_m", s.environment.tissue_depth_m,
                           "environment.wall_position_m", s.environment.wall_position_m, false)) {
    return p;
  }
  const BacksteppingParams& b = s.backstepping;
  if (auto p = check_below("backstepping.p_min", b.p_min, "backstepping.p_max", b.p_max, false)) {
    return p;
  }
  if (b.p_hat_initial < b.p_min || b.p_hat_initial > b.p_max) {
    return Problem{{"backstepping.p_hat_initial", "backstepping.p_min", "backstepping.p_max"},
                   "backstepping.p_hat_initial = " + format_number(b.p_hat_initial) +
                       ": must be in [backstepping.p_min, backstepping.p_max] = [" +
                       format_number(b.p_min) + ", " + format_number(b.p_max) + "]"};
  }
  if (auto p = check_below("safety.resume_max_gap_s", s.safety.resume_max_gap_s,
                           "safety.command_timeout_s", s.safety.command_timeout_s, true)) {
    return p;
  }
  if (auto p = check_lattice("backstepping.rbf_eps", b.rbf_eps, kRbfEpsAxes)) return p;
  return check_lattice("backstepping.rbf_alpha", b.rbf_alpha, kRbfAlphaAxes);
}

}  // namespace

std::vector<Field> fields(Scenario& s) {
  std::vector<Field> f = {
      {"name", &s.name, kAny},
      {"simulation.duration_s", &s.simulation.duration_s, kDuration},
      {"simulation.step_s", &s.simulation.step_s, kStep},
      {"plant.mass_kg", &s.plant.mass_kg, kPositive},
      {"plant.damping_n_s_per_m", &s.plant.damping_n_s_per_m, kNonNegative},
      {"plant.initial_position_m", &s.plant.initial_position_m, kAny},
      {"plant.initial_velocity_mps", &s.plant.initial_velocity_mps, kAny},
      {"environment.tissue_depth_m", &s.environment.tissue_depth_m, kPositive},
      {"environment.tissue_stiffness_base_n_per_m", &s.environment.tissue_stiffness_base_n_per_m,
       kNonNegative},
      {"environment.tissue_stiffness_quadratic_n_per_m",
       &s.environment.tissue_stiffness_quadratic_n_per_m, kNonNegative},
      {"environment.tissue_damping_n_s_per_m", &s.environment.tissue_damping_n_s_per_m,
       kNonNegative},
      {"environment.wall_position_m", &s.environment.wall_position_m, kPositive},
      {"environment.wall_stiffness_n_per_m", &s.environment.wall_stiffness_n_per_m, kPositive},
      {"environment.wall_damping_n_s_per_m", &s.environment.wall_damping_n_s_per_m, kNonNegative},
      {"operator_model.desired_velocity_mps", &s.operator_model.desired_velocity_mps, kAny},
      {"operator_model.proportional_gain_n_s_per_m", &s.operator_model.proportional_gain_n_s_per_m,
       kNonNegative},
      {"operator_model.integral_gain_n_per_m", &s.operator_model.integral_gain_n_per_m,
       kNonNegative},
      {"operator_model.lag_rad_per_s", &s.operator_model.lag_rad_per_s, kPositive},
      {"operator_model.push_force_n", &s.operator_model.push_force_n, kAny},
      {"operator_model.contact_position_m", &s.operator_model.contact_position_m, kPositive},
      {"link.forward_delay_s", &s.link.forward_delay_s, kDelay},
      {"link.backward_delay_s", &s.link.backward_delay_s, kDelay},
      {"passivity.method", &s.passivity.method, kAny},
      {"passivity.tdpa.min_flow_mps", &s.passivity.tdpa.min_flow_mps, kNonNegative},
      {"passivity.tdpa.min_effort_n", &s.passivity.tdpa.min_effort_n, kNonNegative},
      {"passivity.tdpa.max_effort_correction_n", &s.passivity.tdpa.max_effort_correction_n,
       kPositive},
      {"passivity.tdpa.max_flow_correction_mps", &s.passivity.tdpa.max_flow_correction_mps,
       kPositive},
      {"passivity.wave.impedance_n_s_per_m",
       &s.passivity.wave.impedance_n_s_per_m,
       {.lo = 0.0, .hi = 1e6, .lo_open = true}},
      {"passivity.wave.filter_cutoff_hz", &s.passivity.wave.filter_cutoff_hz, kNonNegative},
      {"passivity.wave.guard", &s.passivity.wave.guard, kAny},
      {"master.controller", &s.master.controller, kAny},
      {"command_filter.mode", &s.command_filter.mode, kAny},
      {"command_filter.natural_frequency_rad_per_s", &s.command_filter.natural_frequency_rad_per_s,
       kPositive},
      {"command_filter.damping_ratio", &s.command_filter.damping_ratio, kPositive},
      {"direct.force_scale", &s.direct.force_scale, kPositive},
      {"backstepping.force_scale", &s.backstepping.force_scale, kPositive},
      {"backstepping.lambda", &s.backstepping.lambda, kPositive},
      {"backstepping.g1", &s.backstepping.g1, kPositive},
      {"backstepping.g2", &s.backstepping.g2, kPositive},
      {"backstepping.beta_eps", &s.backstepping.beta_eps, kNonNegative},
      {"backstepping.beta_p", &s.backstepping.beta_p, kNonNegative},
      {"backstepping.beta_alpha", &s.backstepping.beta_alpha, kNonNegative},
      {"backstepping.nu_eps", &s.backstepping.nu_eps, kNonNegative},
      {"backstepping.nu_alpha", &s.backstepping.nu_alpha, kNonNegative},
      {"backstepping.p_hat_initial", &s.backstepping.p_hat_initial, kAny},
      {"backstepping.p_min", &s.backstepping.p_min, kPositive},
      {"backstepping.p_max", &s.backstepping.p_max, kPositive},
  };
  add_lattice(f, "backstepping.rbf_eps", s.backstepping.rbf_eps, kRbfEpsAxes);
  add_lattice(f, "backstepping.rbf_alpha", s.backstepping.rbf_alpha, kRbfAlphaAxes);
  f.push_back({"actuator.max_abs_force_n", &s.actuator.max_abs_force_n, kPositive});
  f.push_back({"actuator.max_abs_force_rate_nps", &s.actuator.max_abs_force_rate_nps, kPositive});
  constexpr Range kRamp{.lo = 0.0, .hi = 60.0, .lo_open = true};
  const std::initializer_list<Field> safety = {
      {"safety.command_timeout_s",
       &s.safety.command_timeout_s,
       {.lo = 0.0, .hi = 10.0, .lo_open = true}},
      {"safety.deadline_misses_to_hold", &s.safety.deadline_misses_to_hold, {.lo = 1, .hi = 1000}},
      {"safety.hold_ramp_s", &s.safety.hold_ramp_s, kRamp},
      {"safety.resume_ramp_s", &s.safety.resume_ramp_s, kRamp},
      {"safety.fresh_commands_to_resume",
       &s.safety.fresh_commands_to_resume,
       {.lo = 1, .hi = 100000}},
      {"safety.resume_max_gap_s",
       &s.safety.resume_max_gap_s,
       {.lo = 0.0, .hi = 10.0, .lo_open = true}},
      {"safety.max_activation_step_n", &s.safety.max_activation_step_n, kNonNegative},
      {"safety.max_abs_operator_force_n", &s.safety.max_abs_operator_force_n, kPositive},
      {"safety.max_abs_operator_force_rate_nps",
       &s.safety.max_abs_operator_force_rate_nps,
       {.lo = 0.0, .hi = 1e9, .lo_open = true}},
      {"safety.max_abs_operator_force_accel_nps2",
       &s.safety.max_abs_operator_force_accel_nps2,
       {.lo = 0.0, .hi = 1e12, .lo_open = true}},
      {"safety.max_command_age_s", &s.safety.max_command_age_s, kNonNegative},
      {"safety.max_clock_skew_s", &s.safety.max_clock_skew_s, {.lo = 0.0, .hi = 10.0}},
  };
  f.insert(f.end(), safety);
  return f;
}

std::optional<Problem> find_problem(const Scenario& s) {
  Scenario copy = s;  // fields() hands out mutable pointers; reading needs no more
  for (const Field& f : fields(copy)) {
    if (auto p = check_field(f)) return p;
  }
  return check_relations(s);
}

std::string format_number(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), result.ptr);
}

}  // namespace ffteleop::scenario_schema
