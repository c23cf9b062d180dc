#include "netem/engine/loss_models.hpp"

#include <algorithm>

namespace ffteleop::netem {

double probability(double percent) { return std::clamp(percent / 100.0, 0.0, 1.0); }

void LossModel::reset(const LossSpec& spec, Rng& rng) {
  if (const auto* random = std::get_if<RandomLoss>(&spec)) {
    Random m;
    m.p = probability(random->loss_pct);
    m.uniform.reset(probability(random->correlation_pct), rng);
    model_ = m;
  } else if (const auto* state = std::get_if<StateLoss>(&spec)) {
    model_ = FourState{probability(state->p13_pct), probability(state->p31_pct),
                       probability(state->p32_pct), probability(state->p23_pct),
                       probability(state->p14_pct), 1};
  } else if (const auto* ge = std::get_if<GilbertElliottLoss>(&spec)) {
    model_ =
        GilbertElliott{probability(ge->p_pct), probability(ge->r_pct),
                       probability(ge->one_minus_h_pct), probability(ge->one_minus_k_pct), false};
  } else {
    model_ = None{};
  }
}

bool LossModel::lost(Rng& rng) {
  if (auto* m = std::get_if<Random>(&model_)) {
    // As tc: no random number is drawn when the loss is 0.
    return m->p > 0.0 && m->uniform.next(rng) < m->p;
  }
  if (auto* m = std::get_if<FourState>(&model_)) {
    const double u = rng.uniform();
    switch (m->state) {
      case 1:
        if (u < m->p14) {
          m->state = 4;
          return true;
        }
        if (u < m->p13 + m->p14) {
          m->state = 3;
          return true;
        }
        return false;
      case 2:
        if (u < m->p23) {
          m->state = 3;
          return true;
        }
        return false;
      case 3:
        if (u < m->p32) {
          m->state = 2;
          return false;
        }
        if (u < m->p31 + m->p32) {
          m->state = 1;
          return false;
        }
        return true;
      default:  // 4: an isolated loss is always followed by a good packet
        m->state = 1;
        return false;
    }
  }
  if (auto* m = std::get_if<GilbertElliott>(&model_)) {
    const bool was_bad = m->bad;
    if (rng.uniform() < (was_bad ? m->r : m->p)) m->bad = !was_bad;
    return rng.uniform() < (was_bad ? m->loss_bad : m->loss_good);
  }
  return false;
}

}  // namespace ffteleop::netem
