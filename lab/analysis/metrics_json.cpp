#include "lab/analysis/metrics_json.hpp"

#include <cmath>
#include <cstdio>

namespace ffteleop {

namespace {

void field(std::string& out, const char* name, const std::optional<double>& value) {
  char buf[96];
  if (value && std::isfinite(*value)) {
    std::snprintf(buf, sizeof buf, ", \"%s\": %.9g", name, *value);
  } else {
    std::snprintf(buf, sizeof buf, ", \"%s\": null", name);
  }
  out += buf;
}

}  // namespace

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (byte < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", byte);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string metrics_to_json(const std::string& controller, const std::string& scenario_name,
                            const Metrics& m) {
  std::string out = "{\"controller\": " + json_string(controller);
  field(out, "rise_time_s", m.rise_time_s);
  field(out, "puncture_overshoot_mps", m.puncture_overshoot_mps);
  field(out, "impact_force_n", m.impact_force_n);
  field(out, "collision_settling_s", m.collision_settling_s);
  field(out, "control_tv_n", m.control_tv_n);
  field(out, "max_abs_fc_dot_nps", m.max_abs_fc_dot_nps);
  field(out, "collision_settling_20_s", m.collision_settling_20_s);
  field(out, "peak_contact_force_n", m.peak_contact_force_n);
  field(out, "max_velocity_after_puncture_mps", m.max_velocity_after_puncture_mps);
  field(out, "final_measured_force_n", m.final_measured_force_n);
  field(out, "max_abs_fc_n", m.max_abs_fc_n);
  field(out, "puncture_time_s", m.puncture_time_s);
  field(out, "contact_time_s", m.contact_time_s);
  field(out, "duration_s", m.duration_s);
  field(out, "max_abs_velocity_mps", m.max_abs_velocity_mps);
  out += ", \"finite\": ";
  out += m.finite ? "true" : "false";
  // Transparency (docs/passivity.md, "Transparency"), SI units as the rest.
  field(out, "force_error_rms_n", m.force_error_rms_n);
  field(out, "contact_force_error_rms_n", m.contact_force_error_rms_n);
  field(out, "max_abs_position_drift_m", m.max_abs_position_drift_m);
  field(out, "dissipated_energy_j", m.dissipated_energy_j);
  out += ", \"scenario\": " + json_string(scenario_name) + "}";
  return out;
}

}  // namespace ffteleop
