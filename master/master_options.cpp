#include "master/master_options.hpp"

#include <sstream>

#include "common/core/model/operator_model_source.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/config/force_profile_csv.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/live/recording_header.hpp"

namespace ffteleop {

namespace po = boost::program_options;

bool MasterOptions::parse(int argc, char** argv) {
  ScenarioOptions scenario_options;
  int wait_ms = static_cast<int>(wait_for_slave.count());
  po::options_description options(
      "Usage: ffteleop-master [options]\n\n"
      "The operator side: runs the operator (by default the paper's model, on the received,\n"
      "delayed slave state) at the scenario's step (1 kHz) and publishes ffteleop/command.\n"
      "Starts once a slave is matched; stops after --duration.\n\nOptions");
  options.add_options()(
      "duration", po::value(&duration_s),
      "operator run time in seconds (default: the scenario's duration + forward delay + 0.5 s, "
      "so the slave is driven to the scenario's end)")(
      "wait-for-slave-ms", po::value(&wait_ms)->default_value(wait_ms),
      "how long to wait for a slave (and, with --operator device, a device) to match "
      "before giving up")(
      "operator", po::value(&operator_spec)->default_value(operator_spec),
      "where Fh comes from, see docs/operator-sources.md:\n"
      "model: the paper's operator model (default);\n"
      "profile:FILE: a force profile, CSV t_s,force_n[,phase] with t in s since the start, "
      "joined by a clamped cubic spline and held before and after;\n"
      "device: a haptic device publishing ffteleop/operator_force on this domain; zero force "
      "when it is silent for safety.command_timeout_s");
  scenario_options.add_to(options);
  live.add_to(options, "master.rec", "master");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, options, "ffteleop-master", vm)) return false;
  live.validate();
  scenario = scenario_options.resolve();
  if (!vm.count("duration")) {
    duration_s = scenario.simulation.duration_s + scenario.link.forward_delay_s + 0.5;
  }
  if (duration_s <= 0) throw po::error("--duration must be > 0");
  if (wait_ms <= 0) throw po::error("--wait-for-slave-ms must be > 0");
  wait_for_slave = std::chrono::milliseconds(wait_ms);
  if (operator_spec == "model") {
    operator_kind = OperatorKind::kModel;
  } else if (operator_spec == "device") {
    operator_kind = OperatorKind::kDevice;
  } else if (operator_spec.rfind("profile:", 0) == 0) {
    operator_kind = OperatorKind::kProfile;
    profile_path = operator_spec.substr(8);
    if (profile_path.empty()) {
      throw po::error("--operator profile:FILE: the FILE is missing (a CSV t_s,force_n[,phase])");
    }
    profile = read_force_profile_csv(profile_path);  // ConfigError, located
  } else {
    throw po::error("--operator '" + operator_spec +
                    "': unknown (allowed: model, profile:FILE, device)");
  }
  return true;
}

OperatorSourceSet make_operator_source(const MasterOptions& options) {
  const Scenario& scenario = options.scenario;
  OperatorSourceSet set;
  switch (options.operator_kind) {
    case OperatorKind::kModel:
      set.source = std::make_unique<OperatorModelSource>(scenario.operator_model);
      break;
    case OperatorKind::kProfile: {
      auto profile = std::make_unique<ForceProfileSource>(options.profile);
      const ForceProfileSource::Peaks& p = profile->peaks();
      const SafetyParams& limits = scenario.safety;
      auto check = [&](double peak, double limit, const char* what, const char* field) {
        if (peak > limit) {
          std::ostringstream m;
          m << options.profile_path << ": the profile's peak " << what << " " << peak
            << " exceeds safety." << field << " = " << limit
            << " (the slave would refuse those commands)";
          throw ConfigError(m.str());
        }
      };
      check(p.force_n, limits.max_abs_operator_force_n, "|Fh| (N)", "max_abs_operator_force_n");
      check(p.force_dot_nps, limits.max_abs_operator_force_rate_nps, "|dFh/dt| (N/s)",
            "max_abs_operator_force_rate_nps");
      check(p.force_ddot_nps2, limits.max_abs_operator_force_accel_nps2, "|d2Fh/dt2| (N/s2)",
            "max_abs_operator_force_accel_nps2");
      if (p.force_n > 1.01 * p.sample_force_n) {
        std::ostringstream m;
        m << options.profile_path << ": the spline overshoots the samples: peak |Fh| " << p.force_n
          << " N against " << p.sample_force_n
          << " N in the file; sample more densely around corners (docs/operator-sources.md)";
        set.warning = m.str();
      }
      set.source = std::move(profile);
      break;
    }
    case OperatorKind::kDevice: {
      auto device = std::make_unique<ExternalDeviceSource>(scenario.safety,
                                                           scenario.safety.command_timeout_s);
      set.device = device.get();
      set.source = std::move(device);
      break;
    }
  }
  return set;
}

RecordingHeader MasterOptions::header(int argc, char** argv) const {
  return make_recording_header("master", "", scenario, argc, argv);
}

}  // namespace ffteleop
