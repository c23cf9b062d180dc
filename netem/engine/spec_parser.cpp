#include "netem/engine/spec_parser.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <system_error>

namespace ffteleop::netem {
namespace {

constexpr std::string_view kKeywords =
    "delay, distribution, loss, duplicate, reorder, gap, rate, slot, seed, trace, reorder-policy, "
    "limit";

// tc reads delay and jitter with get_time() (a bare number is microseconds) but
// slot times with get_time64() (a bare number is nanoseconds). We keep both.
constexpr double kDelayBareUnitNs = 1e3;
constexpr double kSlotBareUnitNs = 1.0;
constexpr double kMaxTimeNs = 1e15;  // 1e6 s: far beyond any useful delay, far from overflow

const std::string kDelayTime =
    "expected a time like 100ms (units s, ms, us, ns; a bare number is microseconds)";
const std::string kSlotTime =
    "expected a time like 800us (units s, ms, us, ns; a bare number is nanoseconds, as in tc's "
    "slot)";
const std::string kNegativeTime = "expected a time like 100ms, not a negative one";
const std::string kTooLong = "expected a time up to 1000000s";
const std::string kPercent = "expected a percentage like 5% (0% to 100%)";
const std::string kPercentRange = "expected a percentage from 0% to 100%";
const std::string kLossModel = "expected random, state, gemodel or a percentage";
const std::string kDistribution = "expected a distribution (uniform, normal, pareto, paretonormal)";
const std::string kRate =
    "expected a rate like 1mbit (bit, kbit, mbit, gbit, tbit, kibit, mibit, gibit, tibit, or bytes "
    "per second: bps, kbps, mbps, gbps, tbps, kibps, mibps, gibps, tibps)";
const std::string kPolicy = "expected a reorder policy (netem, fifo)";

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) {
      return (c >= 'A' && c <= 'Z') ? static_cast<char>(c + 32) : c;
    };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

struct NumberWithSuffix {
  double value = 0.0;
  std::string_view suffix;
};

// A finite decimal number (from_chars: no leading '+', no "inf" or "nan"
// accepted here) and whatever follows it.
std::optional<NumberWithSuffix> split_number(std::string_view word) {
  double value = 0.0;
  const auto result =
      std::from_chars(word.data(), word.data() + word.size(), value, std::chars_format::general);
  if (result.ec != std::errc() || !std::isfinite(value)) return std::nullopt;
  return NumberWithSuffix{value, word.substr(static_cast<std::size_t>(result.ptr - word.data()))};
}

template <typename Int>
std::optional<Int> parse_integer(std::string_view word) {
  Int value{};
  const auto result = std::from_chars(word.data(), word.data() + word.size(), value);
  if (result.ec != std::errc() || result.ptr != word.data() + word.size()) return std::nullopt;
  return value;
}

// tc's get_rate64() suffixes (matched ignoring case, so "kbps" is kilobytes
// per second, as in tc); a bare number is bits per second.
std::optional<double> rate_scale(std::string_view suffix) {
  static constexpr struct {
    std::string_view name;
    double scale;
  } kSuffixes[] = {
      {"bit", 1.0},      {"kibit", 1024.0},       {"kbit", 1e3},
      {"mibit", 0x1p20}, {"mbit", 1e6},           {"gibit", 0x1p30},
      {"gbit", 1e9},     {"tibit", 0x1p40},       {"tbit", 1e12},
      {"bps", 8.0},      {"kibps", 8.0 * 1024.0}, {"kbps", 8e3},
      {"mibps", 0x1p23}, {"mbps", 8e6},           {"gibps", 0x1p33},
      {"gbps", 8e9},     {"tibps", 8.0 * 0x1p40}, {"tbps", 8e12},
  };
  if (suffix.empty()) return 1.0;
  for (const auto& s : kSuffixes) {
    if (iequals(s.name, suffix)) return s.scale;
  }
  return std::nullopt;
}

// tc's get_size() suffixes for byte counts.
std::optional<double> size_scale(std::string_view suffix) {
  static constexpr struct {
    std::string_view name;
    double scale;
  } kSuffixes[] = {{"b", 1.0},     {"k", 1024.0},   {"kb", 1024.0},   {"kbit", 128.0},
                   {"m", 0x1p20},  {"mb", 0x1p20},  {"mbit", 0x1p17}, {"g", 0x1p30},
                   {"gb", 0x1p30}, {"gbit", 0x1p27}};
  if (suffix.empty()) return 1.0;
  for (const auto& s : kSuffixes) {
    if (iequals(s.name, suffix)) return s.scale;
  }
  return std::nullopt;
}

class SpecParser {
 public:
  SpecParser(const std::vector<Word>& words, const SpecContext& context)
      : words_(words), context_(context) {}

  ImpairmentSpec run() {
    while (pos_ < words_.size()) {
      const std::size_t index = pos_++;
      keyword(index);
      last_keyword_ = words_[index].text;
    }
    validate();
    return spec_;
  }

 private:
  [[noreturn]] void fail(std::size_t index, const std::string& problem) const {
    const Word* word = index < words_.size() ? &words_[index] : nullptr;
    throw SpecError(context_, context_.first_word_number + index, word, problem);
  }

  std::string_view text(std::size_t index) const { return words_[index].text; }

  bool next_is_numeric() const { return pos_ < words_.size() && looks_numeric(text(pos_)); }

  bool next_is(std::string_view word) const { return pos_ < words_.size() && text(pos_) == word; }

  // The next word, which `keyword` requires (tc's NEXT_ARG: taken whatever it is).
  std::size_t required(std::string_view keyword, const std::string& expected) {
    if (pos_ >= words_.size()) fail(pos_, expected + " after '" + std::string(keyword) + "'");
    return pos_++;
  }

  // Each keyword once: tc lets most repeat (the last wins), which hides typos.
  void once(std::size_t index, const std::string& name) {
    const auto [it, inserted] = seen_.emplace(name, index);
    if (!inserted) {
      fail(index, "expected each keyword once: '" + name + "' is already word " +
                      std::to_string(context_.first_word_number + it->second));
    }
  }

  void keyword(std::size_t index) {
    const std::string_view key = text(index);
    if (key == "delay" || key == "latency") {
      delay(index);
    } else if (key == "distribution") {
      once(index, "distribution");
      const std::size_t i = required(key, kDistribution);
      const auto distribution = distribution_from_name(text(i));
      if (!distribution) fail(i, kDistribution);
      spec_.delay.distribution = *distribution;
    } else if (key == "loss" || key == "drop") {
      loss(index);
    } else if (key == "duplicate") {
      once(index, "duplicate");
      spec_.duplicate.duplicate_pct = percent(required(key, kPercent));
      if (next_is_numeric()) spec_.duplicate.correlation_pct = percent(pos_++);
    } else if (key == "reorder") {
      once(index, "reorder");
      spec_.reorder.reorder_pct = percent(required(key, kPercent));
      if (next_is_numeric()) spec_.reorder.correlation_pct = percent(pos_++);
    } else if (key == "gap") {
      once(index, "gap");
      const std::string expected = "expected a gap, a whole number of packets from 1";
      const std::size_t i = required(key, expected);
      const auto gap = parse_integer<std::uint32_t>(text(i));
      if (!gap || *gap == 0) fail(i, expected);
      spec_.reorder.gap = *gap;
    } else if (key == "rate") {
      rate(index);
    } else if (key == "slot") {
      slot(index);
    } else if (key == "seed") {
      once(index, "seed");
      const std::string expected = "expected a seed, a whole number from 0 to 18446744073709551615";
      const std::size_t i = required(key, expected);
      const auto seed = parse_integer<std::uint64_t>(text(i));
      if (!seed) fail(i, expected);
      spec_.seed = *seed;
    } else if (key == "trace") {
      once(index, "trace");
      spec_.trace = TraceSpec{std::string(text(required(key, "expected a file name"))), nullptr};
    } else if (key == "limit") {
      once(index, "limit");
      const std::string expected =
          "expected a limit, a whole number of packets from 1 to " + std::to_string(kMaxLimit);
      const std::size_t i = required(key, expected);
      const auto limit = parse_integer<std::uint32_t>(text(i));
      if (!limit || *limit == 0 || *limit > kMaxLimit) fail(i, expected);
      spec_.limit = *limit;
    } else if (key == "reorder-policy") {
      once(index, "reorder-policy");
      const std::size_t i = required(key, kPolicy);
      if (text(i) == "netem") {
        spec_.reorder_policy = ReorderPolicy::kNetem;
      } else if (text(i) == "fifo") {
        spec_.reorder_policy = ReorderPolicy::kFifo;
      } else {
        fail(i, kPolicy);
      }
    } else {
      unknown(index);
    }
  }

  [[noreturn]] void unknown(std::size_t index) const {
    const std::string_view key = text(index);
    std::string problem = "expected a keyword (" + std::string(kKeywords) + ")";
    if (looks_numeric(key)) {
      problem += last_keyword_.empty()
                     ? ": a number must follow a keyword, as in delay 100ms 10ms"
                     : ": '" + std::string(last_keyword_) + "' takes no more numbers";
    } else if (key == "jitter") {
      problem += ": a jitter is written after the delay, as in delay 100ms 10ms";
    } else if (key == "corrupt") {
      problem +=
          ": tc's 'corrupt' is not supported (samples are delayed, dropped or duplicated, "
          "never altered)";
    } else if (key == "ecn") {
      problem += ": tc's 'ecn' is not supported (samples carry no ECN bits)";
    }
    fail(index, problem);
  }

  void delay(std::size_t index) {
    once(index, "delay");
    DelaySpec& d = spec_.delay;
    d.delay_ns = time(required(text(index), kDelayTime), kDelayBareUnitNs, kDelayTime);
    if (!next_is_numeric()) return;
    d.jitter_ns = time(pos_++, kDelayBareUnitNs, kDelayTime);
    if (next_is_numeric()) d.correlation_pct = percent(pos_++);
  }

  void loss(std::size_t index) {
    once(index, "loss");
    const std::string_view key = text(index);
    const std::size_t i = required(key, kLossModel);
    const std::string_view model = text(i);
    if (looks_numeric(model) || model == "random") {
      // "loss 1%" is tc's older spelling of "loss random 1%".
      RandomLoss random;
      random.loss_pct = percent(model == "random" ? required("loss random", kPercent) : i);
      if (next_is_numeric()) random.correlation_pct = percent(pos_++);
      spec_.loss = random;
    } else if (model == "state") {
      StateLoss state;
      state.p13_pct = percent(required("loss state", kPercent));
      state.p31_pct = 100.0 - state.p13_pct;
      for (double* p : {&state.p31_pct, &state.p32_pct, &state.p23_pct, &state.p14_pct}) {
        if (!next_is_numeric()) break;
        *p = percent(pos_++);
      }
      spec_.loss = state;
      state_index_ = i;
    } else if (model == "gemodel") {
      GilbertElliottLoss ge;
      ge.p_pct = percent(required("loss gemodel", kPercent));
      ge.r_pct = 100.0 - ge.p_pct;
      for (double* p : {&ge.r_pct, &ge.one_minus_h_pct, &ge.one_minus_k_pct}) {
        if (!next_is_numeric()) break;
        *p = percent(pos_++);
      }
      spec_.loss = ge;
    } else {
      fail(i, kLossModel);
    }
  }

  void rate(std::size_t index) {
    once(index, "rate");
    const std::size_t i = required(text(index), kRate);
    const std::string_view word = text(i);
    if (word.find('%') != std::string_view::npos) {
      fail(i, "expected a rate like 1mbit: a percentage of a device's rate has no meaning here");
    }
    const auto number = split_number(word);
    const auto scale = number ? rate_scale(number->suffix) : std::nullopt;
    if (!scale || number->value < 0.0) fail(i, kRate);
    const double bits = number->value * *scale;
    if (bits < 0.5) fail(i, "expected a rate of at least 1bit");
    if (bits > 1e18) fail(i, "expected a rate up to 1000000tbit");
    RateSpec& r = spec_.rate;
    r.bits_per_second = static_cast<std::uint64_t>(std::llround(bits));
    if (!next_is_numeric()) return;
    r.packet_overhead = integer<std::int32_t>(pos_++, "expected a packet overhead in bytes");
    if (!next_is_numeric()) return;
    r.cell_size = integer<std::uint32_t>(pos_++, "expected a cell size in bytes");
    if (!next_is_numeric()) return;
    r.cell_overhead = integer<std::int32_t>(pos_++, "expected a cell overhead in bytes");
  }

  void slot(std::size_t index) {
    once(index, "slot");
    SlotSpec s;
    const std::size_t i = required(text(index), kSlotTime);
    if (text(i) == "distribution") fail(i, kSlotTime + ": 'slot distribution' is not supported");
    s.min_delay_ns = time(i, kSlotBareUnitNs, kSlotTime);
    s.max_delay_ns = s.min_delay_ns;
    if (next_is_numeric()) {
      const std::size_t j = pos_++;
      s.max_delay_ns = time(j, kSlotBareUnitNs, kSlotTime);
      if (s.max_delay_ns < s.min_delay_ns) {
        fail(j, "expected a time not less than the minimum " + format_time(s.min_delay_ns));
      }
    }
    bool packets = false;
    bool bytes = false;
    while (true) {
      if (!packets && next_is("packets")) {
        packets = true;
        const std::string expected = "expected a number of packets per slot";
        s.max_packets = integer<std::uint64_t>(required(text(pos_++), expected), expected);
      } else if (!bytes && next_is("bytes")) {
        bytes = true;
        s.max_bytes = size(required(text(pos_++), "expected a size in bytes like 1500 or 64kb"));
      } else {
        break;
      }
    }
    spec_.slot = s;
  }

  std::int64_t time(std::size_t index, double bare_unit_ns, const std::string& expected) const {
    const auto ns = parse_time_ns(text(index), bare_unit_ns);
    if (!ns) fail(index, expected);
    if (*ns < 0.0) fail(index, kNegativeTime);
    if (*ns > kMaxTimeNs) fail(index, kTooLong);
    return std::llround(*ns);
  }

  double percent(std::size_t index) const {
    const auto number = split_number(text(index));
    if (!number || (!number->suffix.empty() && number->suffix != "%")) fail(index, kPercent);
    if (number->value < 0.0 || number->value > 100.0) fail(index, kPercentRange);
    return number->value + 0.0;  // + 0.0 turns -0 into 0
  }

  template <typename Int>
  Int integer(std::size_t index, const std::string& what) const {
    const auto value = parse_integer<Int>(text(index));
    if (!value) {
      fail(index,
           what + ", a whole number" + (std::numeric_limits<Int>::is_signed ? "" : " from 0"));
    }
    return *value;
  }

  std::uint64_t size(std::size_t index) const {
    const std::string expected = "expected a size in bytes like 1500 or 64kb";
    const auto number = split_number(text(index));
    const auto scale = number ? size_scale(number->suffix) : std::nullopt;
    if (!scale || number->value < 0.0 || number->value * *scale > 1e15) fail(index, expected);
    return static_cast<std::uint64_t>(std::llround(number->value * *scale));
  }

  // Checks that need the whole spec; each names the keyword it is about.
  void validate() const {
    const auto at = [this](const char* name) { return seen_.at(name); };
    const DelaySpec& d = spec_.delay;
    if (seen_.contains("distribution") && (d.delay_ns == 0 || d.jitter_ns == 0)) {
      fail(at("distribution"),
           "'distribution " + std::string(distribution_name(d.distribution)) +
               "' needs a delay and a jitter, as in delay 100ms 10ms distribution normal");
    }
    if (seen_.contains("gap") && spec_.reorder.reorder_pct == 0.0) {
      fail(at("gap"), "gap needs a reorder percentage, as in reorder 25% gap 5");
    }
    if (spec_.reorder.reorder_pct > 0.0 && d.delay_ns == 0 && !spec_.trace) {
      fail(at("reorder"),
           "reorder needs a delay (the reordered samples are sent at once while the others wait), "
           "as in delay 10ms reorder 25%");
    }
    if (spec_.reorder.reorder_pct > 0.0 && spec_.reorder_policy == ReorderPolicy::kFifo) {
      fail(at("reorder-policy"),
           "reorder-policy fifo contradicts reorder: fifo lets no sample overtake another");
    }
    if (spec_.trace) {
      for (const char* replaced : {"delay", "loss"}) {
        if (seen_.contains(replaced)) {
          fail(at("trace"), "trace replaces delay and loss: remove '" + std::string(replaced) +
                                "' or the trace");
        }
      }
    }
    if (const auto* state = std::get_if<StateLoss>(&spec_.loss)) {
      if (state->p13_pct + state->p14_pct > 100.0) {
        fail(state_index_, "P13 + P14 must not exceed 100%");
      }
      if (state->p31_pct + state->p32_pct > 100.0) {
        fail(state_index_, "P31 + P32 must not exceed 100%");
      }
    }
  }

  const std::vector<Word>& words_;
  const SpecContext& context_;
  std::size_t pos_ = 0;
  std::string_view last_keyword_;
  std::size_t state_index_ = 0;
  std::map<std::string, std::size_t, std::less<>> seen_;
  ImpairmentSpec spec_;
};

}  // namespace

std::optional<double> parse_time_ns(std::string_view word, std::optional<double> bare_unit_ns) {
  static constexpr struct {
    std::string_view name;
    double ns;
  } kUnits[] = {{"s", 1e9},     {"sec", 1e9},   {"secs", 1e9}, {"ms", 1e6},
                {"msec", 1e6},  {"msecs", 1e6}, {"us", 1e3},   {"usec", 1e3},
                {"usecs", 1e3}, {"ns", 1.0},    {"nsec", 1.0}, {"nsecs", 1.0}};
  const auto number = split_number(word);
  if (!number) return std::nullopt;
  if (number->suffix.empty()) {
    if (!bare_unit_ns) return std::nullopt;
    return number->value * *bare_unit_ns;
  }
  for (const auto& unit : kUnits) {
    if (iequals(unit.name, number->suffix)) return number->value * unit.ns;
  }
  return std::nullopt;
}

ImpairmentSpec parse_spec_words(const std::vector<Word>& words, const SpecContext& context) {
  return SpecParser(words, context).run();
}

ImpairmentSpec parse_spec(std::string_view text) {
  SpecContext context;
  context.end = end_of(text);
  context.show_line = context.end.line > 1;
  return parse_spec_words(split_words(text), context);
}

}  // namespace ffteleop::netem
