#include "netem/engine/spec_parser.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ffteleop::netem {
namespace {

const std::string kKeywords =
    "expected a keyword (delay, distribution, loss, duplicate, reorder, gap, rate, slot, seed, "
    "trace, reorder-policy, limit)";
const std::string kTime =
    "expected a time like 100ms (units s, ms, us, ns; a bare number is microseconds)";
const std::string kPercent = "expected a percentage like 5% (0% to 100%)";
const std::string kRange = "expected a percentage from 0% to 100%";
const std::string kLimit = "expected a limit, a whole number of packets from 1 to 1000000";

std::string error_of(const std::string& spec) {
  try {
    parse_spec(spec);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "(no error)";
}

struct BadSpec {
  std::string spec;
  std::string message;
};

TEST(SpecParser, MalformedSpecsGiveExactMessages) {
  const std::vector<BadSpec> cases = {
      // unknown word
      {"delya 100ms", "netem spec: word 1 'delya' (column 1): " + kKeywords},
      // missing time, at the end and before the next keyword
      {"delay", "netem spec: word 2 (end of spec, column 6): " + kTime + " after 'delay'"},
      {"loss 1% delay", "netem spec: word 4 (end of spec, column 14): " + kTime + " after 'delay'"},
      {"delay loss 1%", "netem spec: word 2 'loss' (column 7): " + kTime},
      // bad unit
      {"delay 100mm", "netem spec: word 2 '100mm' (column 7): " + kTime},
      {"loss random 5%%", "netem spec: word 3 '5%%' (column 13): " + kPercent},
      // percent > 100, also as a correlation
      {"loss 150%", "netem spec: word 2 '150%' (column 6): " + kRange},
      {"delay 100ms 10ms 150%", "netem spec: word 4 '150%' (column 18): " + kRange},
      // negative
      {"delay -5ms",
       "netem spec: word 2 '-5ms' (column 7): expected a time like 100ms, not a negative one"},
      {"duplicate -1%", "netem spec: word 2 '-1%' (column 11): " + kRange},
      // jitter without delay
      {"jitter 10ms", "netem spec: word 1 'jitter' (column 1): " + kKeywords +
                          ": a jitter is written after the delay, as in delay 100ms 10ms"},
      {"10ms 5ms", "netem spec: word 1 '10ms' (column 1): " + kKeywords +
                       ": a number must follow a keyword, as in delay 100ms 10ms"},
      {"delay 100ms distribution normal",
       "netem spec: word 3 'distribution' (column 13): 'distribution normal' needs a delay and a "
       "jitter, as in delay 100ms 10ms distribution normal"},
      // unknown distribution
      {"delay 100ms 10ms distribution gauss",
       "netem spec: word 5 'gauss' (column 31): expected a distribution (uniform, normal, pareto, "
       "paretonormal)"},
      // trailing garbage
      {"delay 100ms 10ms 25% 7",
       "netem spec: word 5 '7' (column 22): " + kKeywords + ": 'delay' takes no more numbers"},
      {"loss 1% 25% x", "netem spec: word 4 'x' (column 13): " + kKeywords},
      // the rest of the grammar
      {"delay 10ms delay 20ms",
       "netem spec: word 3 'delay' (column 12): expected each keyword once: 'delay' is already "
       "word 1"},
      {"loss bursty 5%",
       "netem spec: word 2 'bursty' (column 6): expected random, state, gemodel or a percentage"},
      {"loss state 60% 50% 50% 100% 50%",
       "netem spec: word 2 'state' (column 6): P13 + P14 must not exceed 100%"},
      {"gap 5 delay 10ms",
       "netem spec: word 1 'gap' (column 1): gap needs a reorder percentage, as in reorder 25% "
       "gap 5"},
      {"delay 1ms reorder 5% gap 0",
       "netem spec: word 6 '0' (column 26): expected a gap, a whole number of packets from 1"},
      {"reorder 25%",
       "netem spec: word 1 'reorder' (column 1): reorder needs a delay (the reordered samples are "
       "sent at once while the others wait), as in delay 10ms reorder 25%"},
      {"rate 1mbyte",
       "netem spec: word 2 '1mbyte' (column 6): expected a rate like 1mbit (bit, kbit, mbit, "
       "gbit, tbit, kibit, mibit, gibit, tibit, or bytes per second: bps, kbps, mbps, gbps, "
       "tbps, kibps, mibps, gibps, tibps)"},
      {"rate 50%",
       "netem spec: word 2 '50%' (column 6): expected a rate like 1mbit: a percentage of a "
       "device's rate has no meaning here"},
      {"rate 1mbit x", "netem spec: word 3 'x' (column 12): " + kKeywords},
      {"rate 1mbit 1.5",
       "netem spec: word 3 '1.5' (column 12): expected a packet overhead in bytes, a whole "
       "number"},
      {"slot 2ms 1ms",
       "netem spec: word 3 '1ms' (column 10): expected a time not less than the minimum 2ms"},
      {"slot distribution normal 1ms 1ms",
       "netem spec: word 2 'distribution' (column 6): expected a time like 800us (units s, ms, "
       "us, ns; a bare number is nanoseconds, as in tc's slot): 'slot distribution' is not "
       "supported"},
      {"slot 1ms packets",
       "netem spec: word 4 (end of spec, column 17): expected a number of packets per slot after "
       "'packets'"},
      {"seed -1",
       "netem spec: word 2 '-1' (column 6): expected a seed, a whole number from 0 to "
       "18446744073709551615"},
      {"reorder-policy lifo",
       "netem spec: word 2 'lifo' (column 16): expected a reorder policy (netem, fifo)"},
      {"delay 10ms reorder 5% reorder-policy fifo",
       "netem spec: word 5 'reorder-policy' (column 23): reorder-policy fifo contradicts reorder: "
       "fifo lets no sample overtake another"},
      {"trace t.csv delay 10ms",
       "netem spec: word 1 'trace' (column 1): trace replaces delay and loss: remove 'delay' or "
       "the trace"},
      {"trace", "netem spec: word 2 (end of spec, column 6): expected a file name after 'trace'"},
      {"corrupt 1%", "netem spec: word 1 'corrupt' (column 1): " + kKeywords +
                         ": tc's 'corrupt' is not supported (samples are delayed, dropped or "
                         "duplicated, never altered)"},
      {"delay 2000000s",
       "netem spec: word 2 '2000000s' (column 7): expected a time up to 1000000s"},
      {"delay nan", "netem spec: word 2 'nan' (column 7): " + kTime},
      // limit: tc's packets, from 1, bounded
      {"limit 0", "netem spec: word 2 '0' (column 7): " + kLimit},
      {"limit -5", "netem spec: word 2 '-5' (column 7): " + kLimit},
      {"limit 1000001", "netem spec: word 2 '1000001' (column 7): " + kLimit},
      {"limit 4294967296", "netem spec: word 2 '4294967296' (column 7): " + kLimit},
      {"limit 10k", "netem spec: word 2 '10k' (column 7): " + kLimit},
      {"limit", "netem spec: word 2 (end of spec, column 6): " + kLimit + " after 'limit'"},
      {"limit 10 delay 1s limit 20",
       "netem spec: word 5 'limit' (column 19): expected each keyword once: 'limit' is already "
       "word 1"},
      // several lines: the line is named too
      {"delay 100ms\n  loss 2x", "netem spec: word 4 '2x' (line 2, column 8): " + kPercent},
  };
  for (const BadSpec& c : cases) EXPECT_EQ(error_of(c.spec), c.message) << c.spec;
}

TEST(SpecParser, ErrorCarriesTheWordPositionAndColumn) {
  try {
    parse_spec("delay 100ms foo");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.word_number(), 3u);
    EXPECT_EQ(e.word(), "foo");
    EXPECT_EQ(e.line(), 1u);
    EXPECT_EQ(e.column(), 13u);
    EXPECT_EQ(e.problem(), kKeywords);
  }
}

TEST(SpecParser, EmptySpecMeansNoImpairment) {
  for (const char* text : {"", "   ", "\t\n"}) {
    const ImpairmentSpec spec = parse_spec(text);
    EXPECT_EQ(spec, ImpairmentSpec{});
    EXPECT_TRUE(is_identity(spec));
    EXPECT_EQ(to_string(spec), "");
  }
  EXPECT_FALSE(is_identity(parse_spec("delay 1ms")));
  EXPECT_TRUE(is_identity(parse_spec("seed 3")));
  EXPECT_TRUE(is_identity(parse_spec("limit 5")));  // holds nothing back by itself
}

TEST(SpecParser, LimitIsTcsWithItsDefault) {
  EXPECT_EQ(ImpairmentSpec{}.limit, 1000u);
  EXPECT_EQ(parse_spec("delay 1s").limit, 1000u);
  EXPECT_EQ(parse_spec("delay 1s limit 1").limit, 1u);
  EXPECT_EQ(parse_spec("limit 1000000 delay 1s").limit, 1'000'000u);
}

TEST(SpecParser, ReadsTheInterfacesExample) {
  const ImpairmentSpec spec = parse_spec(
      "delay 100ms 10ms 25% distribution normal loss 1% 25% duplicate 0.1% reorder 5% 50% gap 3");
  EXPECT_EQ(spec.delay, (DelaySpec{100'000'000, 10'000'000, 25.0, DelayDistribution::kNormal}));
  EXPECT_EQ(spec.loss, LossSpec(RandomLoss{1.0, 25.0}));
  EXPECT_EQ(spec.duplicate, (DuplicateSpec{0.1, 0.0}));
  EXPECT_EQ(spec.reorder, (ReorderSpec{5.0, 50.0, 3}));
}

TEST(SpecParser, TimesFollowTc) {
  // tc's get_time(): a bare number is microseconds; units in any case.
  EXPECT_EQ(parse_spec("delay 100").delay.delay_ns, 100'000);
  EXPECT_EQ(parse_spec("delay 1.5ms").delay.delay_ns, 1'500'000);
  EXPECT_EQ(parse_spec("delay 2SEC 3Msecs").delay.jitter_ns, 3'000'000);
  EXPECT_EQ(parse_spec("delay 7usec").delay.delay_ns, 7'000);
  EXPECT_EQ(parse_spec("delay 250ns").delay.delay_ns, 250);
  EXPECT_EQ(parse_spec("latency 1s").delay.delay_ns, 1'000'000'000);
  // tc's get_time64() for slot: a bare number is nanoseconds.
  EXPECT_EQ(parse_spec("slot 800 1000").slot->min_delay_ns, 800);
  EXPECT_EQ(parse_spec("slot 800us").slot->max_delay_ns, 800'000);
}

TEST(SpecParser, LossModelDefaultsAreTcs) {
  EXPECT_EQ(parse_spec("loss state 5%").loss, LossSpec(StateLoss{5.0, 95.0, 0.0, 100.0, 0.0}));
  EXPECT_EQ(parse_spec("loss state 5% 30%").loss, LossSpec(StateLoss{5.0, 30.0, 0.0, 100.0, 0.0}));
  EXPECT_EQ(parse_spec("loss gemodel 1%").loss,
            LossSpec(GilbertElliottLoss{1.0, 99.0, 100.0, 0.0}));
  EXPECT_EQ(parse_spec("loss gemodel 1% 10% 70%").loss,
            LossSpec(GilbertElliottLoss{1.0, 10.0, 70.0, 0.0}));
  EXPECT_EQ(parse_spec("drop 3").loss, LossSpec(RandomLoss{3.0, 0.0}));
  EXPECT_EQ(parse_spec("loss random 3").loss, LossSpec(RandomLoss{3.0, 0.0}));
}

TEST(SpecParser, RatesFollowTc) {
  EXPECT_EQ(parse_spec("rate 1kbit").rate.bits_per_second, 1'000u);
  EXPECT_EQ(parse_spec("rate 1Mbit").rate.bits_per_second, 1'000'000u);
  EXPECT_EQ(parse_spec("rate 1kibit").rate.bits_per_second, 1'024u);
  EXPECT_EQ(parse_spec("rate 500").rate.bits_per_second, 500u);      // bare: bit/s
  EXPECT_EQ(parse_spec("rate 1kbps").rate.bits_per_second, 8'000u);  // tc: kilobytes/s
  EXPECT_EQ(parse_spec("rate 2bps").rate.bits_per_second, 16u);
  EXPECT_EQ(parse_spec("rate 1mbit 20 48 -4").rate, (RateSpec{1'000'000, 20, 48, -4}));
  EXPECT_EQ(parse_spec("rate 1mbit -20").rate.packet_overhead, -20);
}

TEST(SpecParser, KeywordsMayComeInAnyOrder) {
  EXPECT_EQ(parse_spec("gap 3 loss 1% reorder 5% delay 10ms"),
            parse_spec("delay 10ms loss 1% reorder 5% gap 3"));
  EXPECT_EQ(parse_spec("distribution pareto delay 10ms 1ms"),
            parse_spec("delay 10ms 1ms distribution pareto"));
}

TEST(SpecParser, ValidSpecsRoundTripThroughToString) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"delay 100ms", "delay 100ms"},
      {"delay 100ms 10ms 25% distribution normal loss 1% 25% duplicate 0.1% reorder 5% 50% gap 3",
       "delay 100ms 10ms 25% distribution normal loss random 1% 25% duplicate 0.1% reorder 5% "
       "50% gap 3"},
      {"latency 1.5ms", "delay 1500us"},
      {"delay 100", "delay 100us"},
      {"delay 1S 2MSEC", "delay 1s 2ms"},
      {"delay 0 0 25%", "delay 0us 0us 25%"},
      {"delay 10ms 10ms distribution uniform", "delay 10ms 10ms"},
      {"delay 10ms 3ms distribution paretonormal", "delay 10ms 3ms distribution paretonormal"},
      {"loss state 5%", "loss state 5% 95% 0% 100% 0%"},
      {"loss state 1% 30% 10% 5% 0.5%", "loss state 1% 30% 10% 5% 0.5%"},
      {"loss gemodel 1%", "loss gemodel 1% 99% 100% 0%"},
      {"loss gemodel 2% 20% 90% 1%", "loss gemodel 2% 20% 90% 1%"},
      {"loss 0.000001%", "loss random 1e-06%"},
      {"loss 33.333333333333336", "loss random 33.333333333333336%"},
      {"drop 3", "loss random 3%"},
      {"duplicate 10 50", "duplicate 10% 50%"},
      {"delay 10ms reorder 100% gap 5", "delay 10ms reorder 100% gap 5"},
      {"rate 1.5mbit 20 48 -4", "rate 1500kbit 20 48 -4"},
      {"rate 1kbps", "rate 8kbit"},
      {"rate 1mbit 0 53", "rate 1mbit 0 53"},
      {"rate 123bit", "rate 123bit"},
      {"slot 800 1000 packets 3 bytes 64kb", "slot 800ns 1us packets 3 bytes 65536"},
      {"slot 2ms bytes 1500", "slot 2ms 2ms bytes 1500"},
      {"seed 42 reorder-policy fifo delay 1ms 2ms", "delay 1ms 2ms reorder-policy fifo seed 42"},
      {"reorder-policy netem", ""},
      {"trace /tmp/x.csv duplicate 1%", "duplicate 1% trace /tmp/x.csv"},
      {"limit 5 delay 10s", "delay 10s limit 5"},
      {"delay 1ms limit 1000", "delay 1ms"},
      {"seed 3 limit 20 reorder-policy fifo", "reorder-policy fifo limit 20 seed 3"},
  };
  for (const auto& [text, canonical] : cases) {
    const ImpairmentSpec spec = parse_spec(text);
    EXPECT_EQ(to_string(spec), canonical) << text;
    EXPECT_EQ(parse_spec(to_string(spec)), spec) << text;
  }
}

TEST(SpecParser, FormatTimePicksTheLargestExactUnit) {
  EXPECT_EQ(format_time(0), "0us");
  EXPECT_EQ(format_time(3'000'000'000), "3s");
  EXPECT_EQ(format_time(1'500'000'000), "1500ms");
  EXPECT_EQ(format_time(1'500), "1500ns");
  EXPECT_EQ(format_time(2'000), "2us");
}

}  // namespace
}  // namespace ffteleop::netem
