// The loss models of tc-netem, packet by packet, as sch_netem.c runs them.
//
// random   lost if the correlated uniform (random.hpp) is below P.
// state    4-state Markov chain (loss_4state): one uniform per packet picks the
//          transition out of the current state, and the packet is lost if the
//          new state is a loss state (3 or 4). From state 1 it goes to 4 with
//          P14, to 3 with P13; from 2 to 3 with P23; from 3 to 2 with P32, to 1
//          with P31; from 4 always to 1. It starts in state 1.
// gemodel  Gilbert-Elliott (loss_gilb_ell): one uniform moves good->bad with P
//          (bad->good with R), a second one decides the loss with the loss
//          probability of the state the packet arrived in: 1-K in good, 1-H in
//          bad. It starts in the good state.
#pragma once

#include <variant>

#include "netem/engine/impairment_spec.hpp"
#include "netem/engine/random.hpp"

namespace ffteleop::netem {

class LossModel {
 public:
  // No loss until reset() with a model.
  LossModel() = default;

  // Starts `spec`'s model afresh in its initial state, as tc does on a change.
  void reset(const LossSpec& spec, Rng& rng);

  // The fate of the next packet.
  bool lost(Rng& rng);

 private:
  struct None {};
  struct Random {
    double p = 0.0;
    CorrelatedUniform uniform;
  };
  struct FourState {
    double p13 = 0.0, p31 = 0.0, p32 = 0.0, p23 = 0.0, p14 = 0.0;
    int state = 1;
  };
  struct GilbertElliott {
    double p = 0.0, r = 0.0, loss_bad = 0.0, loss_good = 0.0;
    bool bad = false;
  };

  std::variant<None, Random, FourState, GilbertElliott> model_;
};

// A percentage as a probability, clamped to [0, 1].
double probability(double percent);

}  // namespace ffteleop::netem
