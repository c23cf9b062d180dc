// Fixed-bin histogram of delays, for the relay's statistics: constant memory,
// O(1) add, quantiles good to one bin width (0.1 ms by default over 0-1 s).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace ffteleop::netem {

class DelayHistogram {
 public:
  // Bins of `bin_width_ns` over [0, range_ns); the rest goes to the underflow
  // (negative delays, e.g. from clocks that disagree) and overflow bins.
  // Throws std::invalid_argument unless 0 < bin_width_ns <= range_ns and
  // there are at most 10^8 bins.
  explicit DelayHistogram(std::int64_t bin_width_ns = 100'000,
                          std::int64_t range_ns = 1'000'000'000);

  void add(std::int64_t delay_ns);
  void clear();

  std::uint64_t count() const { return count_; }  // every delay added
  std::uint64_t underflow() const { return underflow_; }
  std::uint64_t overflow() const { return overflow_; }
  std::size_t bins() const { return bins_.size(); }
  std::uint64_t bin_count(std::size_t bin) const { return bins_.at(bin); }
  std::int64_t bin_width_ns() const { return bin_width_ns_; }

  // Exact, from every delay added; nullopt when empty.
  std::optional<std::int64_t> min_ns() const;
  std::optional<std::int64_t> max_ns() const;
  std::optional<double> mean_ns() const;

  // The q-quantile (0 < q <= 1; the smallest delay with at least q of all
  // below or at it) as the upper edge of its bin: an upper bound, tight to one
  // bin width. In the overflow (underflow) bin, the largest (smallest) delay
  // seen. nullopt when empty.
  std::optional<std::int64_t> quantile_ns(double q) const;

 private:
  std::int64_t bin_width_ns_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  std::uint64_t underflow_ = 0;
  std::uint64_t overflow_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

}  // namespace ffteleop::netem
