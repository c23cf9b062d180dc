#include "common/core/model/command_filter.hpp"

namespace ffteleop {

ForceReference CommandFilter::reference(const CommandFilterState& state,
                                        const ForceCommand& command) const {
  if (is_exact()) {
    return {force_scale_ * command.force_n, force_scale_ * command.force_dot_nps,
            force_scale_ * command.force_ddot_nps2};
  }
  const double w = p_.natural_frequency_rad_per_s;
  const double target = force_scale_ * command.force_n;
  return {state.force_n, state.force_dot_nps,
          w * w * (target - state.force_n) - 2.0 * p_.damping_ratio * w * state.force_dot_nps};
}

CommandFilterState CommandFilter::derivative(const CommandFilterState& state,
                                             const ForceCommand& command) const {
  if (is_exact()) return {};
  const ForceReference ref = reference(state, command);
  return {ref.force_dot_nps, ref.force_ddot_nps2};
}

}  // namespace ffteleop
