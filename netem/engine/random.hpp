// The engine's random numbers: one seeded std::mt19937_64 (its output sequence
// is fixed by the C++ standard, so a seed gives the same decisions on every
// platform), turned into doubles by our own code, not by
// std::uniform_real_distribution, whose algorithm is implementation-defined.
#pragma once

#include <cstdint>
#include <random>

namespace ffteleop::netem {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  void reseed(std::uint64_t seed) { engine_.seed(seed); }

  // Uniform in [0, 1), with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

// tc-netem's "correlated random" (get_crandom in sch_netem.c):
//   next = (1 - rho) * uniform + rho * last.
// As tc itself warns, this is statistically weak: it is not a process with
// correlation rho, and it narrows the distribution of the values (their
// variance is (1 - rho) / (1 + rho) / 12 instead of 1/12), so a correlated
// "loss 5% 50%" loses fewer than 5 % of the samples and a correlated jitter is
// smaller than asked. We reproduce it as it is so that specs mean what they
// mean under tc.
class CorrelatedUniform {
 public:
  // Like init_crandom: `last` starts as a fresh uniform number.
  void reset(double rho, Rng& rng) {
    rho_ = rho;
    last_ = rng.uniform();
  }

  double next(Rng& rng) {
    const double u = rng.uniform();
    if (rho_ == 0.0) return u;  // as tc: no correlation, and `last` is left alone
    last_ = (1.0 - rho_) * u + rho_ * last_;
    return last_;
  }

 private:
  double rho_ = 0.0;
  double last_ = 0.0;
};

}  // namespace ffteleop::netem
