// An impairment spec as plain data: what parse_spec() reads from the tc-netem
// words and to_string() writes back (README.md in this directory has the
// grammar). Percentages are kept as written (5 for "5%"), times in integer
// nanoseconds, so that a spec survives to_string() and parse_spec() unchanged.
// A default-constructed spec means no impairment.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "netem/engine/distributions.hpp"

namespace ffteleop::netem {

struct Trace;  // trace_replay.hpp

// delay TIME [JITTER [CORRELATION]] [distribution NAME]
struct DelaySpec {
  std::int64_t delay_ns = 0;
  std::int64_t jitter_ns = 0;
  double correlation_pct = 0.0;
  DelayDistribution distribution = DelayDistribution::kUniform;
  bool operator==(const DelaySpec&) const = default;
};

// loss [random] PERCENT [CORRELATION]
struct RandomLoss {
  double loss_pct = 0.0;
  double correlation_pct = 0.0;
  bool operator==(const RandomLoss&) const = default;
};

// loss state P13 [P31 [P32 [P23 [P14]]]]: the 4-state Markov chain of
// Salsano et al. (1 good, 2 good within a burst, 3 lost within a burst,
// 4 isolated loss); tc's defaults P31 = 100 - P13, P32 = 0, P23 = 100, P14 = 0
// make it Bernoulli with P13.
struct StateLoss {
  double p13_pct = 0.0;
  double p31_pct = 100.0;
  double p32_pct = 0.0;
  double p23_pct = 100.0;
  double p14_pct = 0.0;
  bool operator==(const StateLoss&) const = default;
};

// loss gemodel P [R [1-H [1-K]]]: Gilbert-Elliott. P is good->bad, R bad->good,
// 1-H the loss probability in the bad state, 1-K in the good state. tc's
// defaults R = 100 - P, 1-H = 100, 1-K = 0 make it Bernoulli with P.
struct GilbertElliottLoss {
  double p_pct = 0.0;
  double r_pct = 100.0;
  double one_minus_h_pct = 100.0;
  double one_minus_k_pct = 0.0;
  bool operator==(const GilbertElliottLoss&) const = default;
};

using LossSpec = std::variant<std::monostate, RandomLoss, StateLoss, GilbertElliottLoss>;

// duplicate PERCENT [CORRELATION]
struct DuplicateSpec {
  double duplicate_pct = 0.0;
  double correlation_pct = 0.0;
  bool operator==(const DuplicateSpec&) const = default;
};

// reorder PERCENT [CORRELATION] [gap DISTANCE]; gap 0 means tc's default 1.
struct ReorderSpec {
  double reorder_pct = 0.0;
  double correlation_pct = 0.0;
  std::uint32_t gap = 0;
  bool operator==(const ReorderSpec&) const = default;
};

// rate RATE [PACKETOVERHEAD [CELLSIZE [CELLOVERHEAD]]]; 0 bit/s means no rate.
struct RateSpec {
  std::uint64_t bits_per_second = 0;
  std::int32_t packet_overhead = 0;
  std::uint32_t cell_size = 0;
  std::int32_t cell_overhead = 0;
  bool operator==(const RateSpec&) const = default;
};

// slot MIN_DELAY [MAX_DELAY] [packets N] [bytes N]; 0 means unlimited.
struct SlotSpec {
  std::int64_t min_delay_ns = 0;
  std::int64_t max_delay_ns = 0;
  std::uint64_t max_packets = 0;
  std::uint64_t max_bytes = 0;
  bool operator==(const SlotSpec&) const = default;
};

// trace FILE. The parser only records the path; load_traces() (trace_replay.hpp)
// reads the file into `data`, so that the engine itself never does I/O. Two
// trace specs are equal when their paths are.
struct TraceSpec {
  std::string path;
  std::shared_ptr<const Trace> data;
  bool operator==(const TraceSpec& other) const { return path == other.path; }
};

// reorder-policy {netem|fifo}
enum class ReorderPolicy { kNetem, kFifo };

// limit PACKETS: tc's meaning and default. At most this many copies wait for
// their release; a copy arriving when that many wait is dropped and counted
// apart from losses. It bounds the memory a long delay or a slow rate holds.
inline constexpr std::uint32_t kDefaultLimit = 1000;
inline constexpr std::uint32_t kMaxLimit = 1'000'000;  // tc allows 2^32 - 1; ~100 MB here

struct ImpairmentSpec {
  DelaySpec delay;
  LossSpec loss;
  DuplicateSpec duplicate;
  ReorderSpec reorder;
  RateSpec rate;
  std::optional<SlotSpec> slot;
  std::optional<TraceSpec> trace;
  ReorderPolicy reorder_policy = ReorderPolicy::kNetem;
  std::uint32_t limit = kDefaultLimit;
  std::optional<std::uint64_t> seed;
  bool operator==(const ImpairmentSpec&) const = default;
};

// True if the spec changes nothing (the empty spec, or only zeros; a seed, a
// reorder policy or a limit alone hold nothing back).
bool is_identity(const ImpairmentSpec& spec);

// The spec in canonical form (fixed keyword order, every value with its unit,
// defaults left out): parse_spec(to_string(s)) == s. The empty spec gives "".
std::string to_string(const ImpairmentSpec& spec);

// Shortest text of a duration with an explicit unit: 1s, 100ms, 1500us, 7ns.
std::string format_time(std::int64_t ns);

}  // namespace ffteleop::netem
