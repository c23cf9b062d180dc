#include "common/core/model/operator_model_source.hpp"

namespace ffteleop {

void OperatorModelSource::reset() { state_ = model_.initial_state(); }

OperatorOutput OperatorModelSource::output(double /*t_s*/, const OperatorPerception& seen) {
  model_.update_phase(state_, seen);
  return model_.output(state_, seen);
}

void OperatorModelSource::step(double /*t_s*/, const OperatorPerception& seen, double dt_s) {
  model_.step(state_, seen, dt_s);
}

}  // namespace ffteleop
