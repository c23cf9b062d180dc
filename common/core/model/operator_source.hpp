// Where the master's operator force comes from, behind one interface
// (docs/operator-sources.md; docs/architecture.md, "Operator sources"): the
// paper's operator model (the default, OperatorModelSource), a scripted or
// recorded force profile (ForceProfileSource), or an external haptic device
// whose driver publishes its force on DDS (ExternalDeviceSource: the edge
// pushes those samples in). Pure: the master's loop, or the offline
// simulator, calls it on its own time; no implementation allocates in
// output() or step().
#pragma once

#include "common/core/model/operator_model.hpp"

namespace ffteleop {

class OperatorSource {
 public:
  virtual ~OperatorSource() = default;

  // Back to t = 0, as at the start of a run.
  virtual void reset() = 0;
  // Fh, Ḟh, F̈h and the phase at time t_s (seconds since the run started),
  // the operator having seen `seen` (the newest state the master accepted).
  // May latch internal decisions (the model's PUSH phase), so it is called
  // once per tick, before step().
  virtual OperatorOutput output(double t_s, const OperatorPerception& seen) = 0;
  // Advances the source over [t_s, t_s + dt_s] with the perception held.
  // Sources that are functions of time (a profile, a device) do nothing here.
  virtual void step(double t_s, const OperatorPerception& seen, double dt_s) = 0;
};

}  // namespace ffteleop
