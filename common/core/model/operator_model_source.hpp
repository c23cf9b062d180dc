// The paper's operator model (common/core/model/operator_model.hpp) as an
// OperatorSource: output() is update_phase() then output(), step() is the
// model's step(). Bit for bit what calling OperatorModel directly gives
// (tests/unit/operator_source_test.cpp). The default source.
#pragma once

#include "common/core/model/operator_source.hpp"

namespace ffteleop {

class OperatorModelSource final : public OperatorSource {
 public:
  explicit OperatorModelSource(const OperatorParams& params)
      : model_(params), state_(model_.initial_state()) {}

  void reset() override;
  OperatorOutput output(double t_s, const OperatorPerception& seen) override;
  void step(double t_s, const OperatorPerception& seen, double dt_s) override;

  const OperatorState& state() const { return state_; }
  const OperatorModel& model() const { return model_; }

 private:
  OperatorModel model_;
  OperatorState state_;
};

}  // namespace ffteleop
