// The slave's command filter (docs/model.md §7 #5): a second-order low-pass on the
// received, scaled command r = Ks·Fh, whose states give Fd, Ḟd and F̈d:
//   F̈d = ω²(r − Fd) − 2ζω Ḟd.
// In `exact` mode Fd and its derivatives are Ks times the received command's.
#pragma once

#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// The desired force the inner loop tracks, with its derivatives.
struct ForceReference {
  double force_n = 0.0;
  double force_dot_nps = 0.0;
  double force_ddot_nps2 = 0.0;
};

struct CommandFilterState {
  double force_n = 0.0;
  double force_dot_nps = 0.0;
};

class CommandFilter {
 public:
  CommandFilter(const CommandFilterParams& params, double force_scale)
      : p_(params), force_scale_(force_scale) {}

  bool is_exact() const { return p_.mode == CommandFilterMode::kExact; }
  ForceReference reference(const CommandFilterState& state, const ForceCommand& command) const;
  // d/dt of the filter state (zero in exact mode: the filter holds no state).
  CommandFilterState derivative(const CommandFilterState& state, const ForceCommand& command) const;

 private:
  CommandFilterParams p_;
  double force_scale_;
};

}  // namespace ffteleop
