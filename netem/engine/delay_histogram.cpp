#include "netem/engine/delay_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ffteleop::netem {

DelayHistogram::DelayHistogram(std::int64_t bin_width_ns, std::int64_t range_ns)
    : bin_width_ns_(bin_width_ns) {
  if (bin_width_ns <= 0 || range_ns < bin_width_ns || range_ns / bin_width_ns > 100'000'000) {
    throw std::invalid_argument("DelayHistogram: need 0 < bin width <= range, at most 1e8 bins");
  }
  bins_.assign(static_cast<std::size_t>((range_ns + bin_width_ns - 1) / bin_width_ns), 0);
}

void DelayHistogram::add(std::int64_t delay_ns) {
  if (delay_ns < 0) {
    ++underflow_;
  } else if (const auto bin = static_cast<std::uint64_t>(delay_ns / bin_width_ns_);
             bin >= bins_.size()) {
    ++overflow_;
  } else {
    ++bins_[bin];
  }
  min_ns_ = count_ == 0 ? delay_ns : std::min(min_ns_, delay_ns);
  max_ns_ = count_ == 0 ? delay_ns : std::max(max_ns_, delay_ns);
  sum_ns_ += static_cast<double>(delay_ns);
  ++count_;
}

void DelayHistogram::clear() {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = underflow_ = overflow_ = 0;
  min_ns_ = max_ns_ = 0;
  sum_ns_ = 0.0;
}

std::optional<std::int64_t> DelayHistogram::min_ns() const {
  return count_ > 0 ? std::optional(min_ns_) : std::nullopt;
}

std::optional<std::int64_t> DelayHistogram::max_ns() const {
  return count_ > 0 ? std::optional(max_ns_) : std::nullopt;
}

std::optional<double> DelayHistogram::mean_ns() const {
  return count_ > 0 ? std::optional(sum_ns_ / static_cast<double>(count_)) : std::nullopt;
}

std::optional<std::int64_t> DelayHistogram::quantile_ns(double q) const {
  if (count_ == 0) return std::nullopt;
  // The rank (1-based) of the q-quantile among the sorted delays.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * count_)));
  std::uint64_t below = underflow_;
  if (rank <= below) return min_ns_;
  for (std::size_t bin = 0; bin < bins_.size(); ++bin) {
    below += bins_[bin];
    if (rank <= below) return static_cast<std::int64_t>(bin + 1) * bin_width_ns_;
  }
  return max_ns_;
}

}  // namespace ffteleop::netem
