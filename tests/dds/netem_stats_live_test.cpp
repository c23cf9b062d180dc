// ffteleop-netem publishes its statistics on ffteleop/netem_stats (the
// master-side domain) about once per second, and the last samples carry the
// counters of its --stats-json at exit. netem runs with --rt as in the live
// tests (a warning only where that is not permitted). This process plays
// master and slave: it writes commands and states at 1 kHz for 2.5 s, then
// goes quiet, so the counters no longer move before netem's last
// publications. About 8 s.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "gtest/gtest.h"
#include "tests/dds/test_domain.hpp"
#include "tests/support/child_process.hpp"

#ifndef FFTELEOP_NETEM
#error "FFTELEOP_NETEM must name the ffteleop-netem executable (tests/dds/CMakeLists.txt)"
#endif

namespace ffteleop::dds {
namespace {

using namespace std::chrono_literals;
using testing::TestDomain;
using Clock = std::chrono::steady_clock;

ParticipantOptions options_for(const TestDomain& domain, const std::string& name) {
  ParticipantOptions options;
  options.domain_id = domain.id();
  options.name = name;
  return options;
}

// The number after "key": inside the object that follows "section": (a flat
// search: --stats-json's layout, not a general JSON parser). NaN if absent.
double json_number(const std::string& json, const std::string& section, const std::string& key) {
  std::size_t at = json.find("\"" + section + "\": {");
  if (at == std::string::npos) return std::nan("");
  at = json.find("\"" + key + "\": ", at);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

TEST(NetemStatsLiveTest, PublishedAboutOncePerSecondWithTheCountersOfItsStatsJson) {
  TestDomain master_domain;
  TestDomain slave_domain;
  const auto dir = std::filesystem::path(::testing::TempDir()) /
                   ("netem_stats_live_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string json_path = (dir / "netem.json").string();
  const std::string forward_spec = "delay 20ms loss 10%";
  const std::string backward_spec = "delay 5ms";

  Participant slave(options_for(slave_domain, "test-slave"));
  CommandReader commands_in(slave);
  StateWriter states_out(slave);
  ffteleop::testing::ChildProcess netem(
      {FFTELEOP_NETEM, "--rt", "--master-domain", std::to_string(master_domain.id()),
       "--slave-domain", std::to_string(slave_domain.id()), "--forward", forward_spec, "--backward",
       backward_spec, "--duration", "6", "--stats-interval-s", "0", "--stats-json", json_path,
       "--wait-for-slave-ms", "20000"},
      (dir / "netem.log").string());
  Participant master(options_for(master_domain, "test-master"));
  CommandWriter commands_out(master);
  StateReader states_in(master);
  NetemStatsReader stats(master);
  ASSERT_TRUE(commands_out.wait_for_match(20s)) << netem.log();
  ASSERT_TRUE(stats.wait_for_match(20s)) << netem.log();

  std::vector<NetemStatsSample> received;
  std::vector<Clock::time_point> received_at;
  std::array<Received<NetemStatsSample>, 16> batch;
  auto take_stats = [&] {
    const std::size_t n = stats.take(batch);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_TRUE(batch[i].wire_valid);
      received.push_back(batch[i].sample);
      received_at.push_back(Clock::now());
    }
  };
  std::array<Received<ForceCommand>, 64> command_batch;
  std::array<Received<SlaveState>, 64> state_batch;
  const auto traffic_end = Clock::now() + 2500ms;
  for (std::uint64_t seq = 1; Clock::now() < traffic_end; ++seq) {
    ForceCommand c;
    c.seq = seq;
    c.stream_id = 1;
    SlaveState s;
    s.seq = seq;
    s.stream_id = 2;
    commands_out.write(c);
    states_out.write(s);
    (void)commands_in.take(command_batch);
    (void)states_in.take(state_batch);
    take_stats();
    std::this_thread::sleep_for(1ms);
  }
  const auto exit_code = netem.wait(15s);
  take_stats();
  ASSERT_EQ(exit_code, 0) << netem.log();
  std::ifstream in(json_path);
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(json.empty()) << netem.log();

  // One pair per publication, consecutive seqs (reliable). The reader joins
  // after netem's first publication (seq 1, at once) but within a second or
  // two: TRANSIENT_LOCAL hands it the last pair it missed.
  ASSERT_GE(received.size(), 10u) << netem.log();
  const std::uint64_t stream_id = received.front().stream_id;
  EXPECT_NE(stream_id, 0u);
  EXPECT_EQ(static_cast<double>(stream_id), json_number(json, "netem_stats", "stream_id"));
  std::map<std::uint64_t, int> directions_per_seq;
  for (std::size_t i = 0; i < received.size(); ++i) {
    const NetemStatsSample& s = received[i];
    EXPECT_EQ(s.stream_id, stream_id);
    EXPECT_EQ(s.seq, received.front().seq + i / 2) << "sample " << i;
    EXPECT_EQ(s.direction, i % 2 == 0 ? NetemDirection::kForward : NetemDirection::kBackward);
    EXPECT_EQ(s.spec_text(),
              s.direction == NetemDirection::kForward ? forward_spec : backward_spec);
    ++directions_per_seq[s.seq];
  }
  for (const auto& [seq, n] : directions_per_seq) EXPECT_EQ(n, 2) << "seq " << seq;
  const double published = json_number(json, "netem_stats", "published");
  EXPECT_EQ(static_cast<double>(received.back().seq), published);
  // 6 s of forwarding: seq 1 at the start, then one a second.
  EXPECT_GE(published, 6.0);
  EXPECT_LE(published, 8.0);
  EXPECT_EQ(json_number(json, "netem_stats", "write_failures"), 0.0);

  // About 1 Hz, by netem's own clocks (elapsed) and by its stamps.
  std::vector<double> periods_s;
  for (std::size_t i = 2; i < received.size(); i += 2) {
    periods_s.push_back(static_cast<double>(received[i].elapsed_ns - received[i - 2].elapsed_ns) *
                        1e-9);
    const double stamp_period_s =
        static_cast<double>(received[i].stamp_ns - received[i - 2].stamp_ns) * 1e-9;
    EXPECT_NEAR(stamp_period_s, periods_s.back(), 0.05);
  }
  std::sort(periods_s.begin(), periods_s.end());
  const double median_s = periods_s[periods_s.size() / 2];
  EXPECT_NEAR(median_s, 1.0, 0.02);
  EXPECT_GT(periods_s.front(), 0.5);
  EXPECT_LT(periods_s.back(), 1.5);
  const double publish_max_us = json_number(json, "netem_stats", "publish_max_us");
  EXPECT_GE(publish_max_us, 0.0);  // reported (how long it held the forwarding thread)
  std::printf(
      "netem_stats: %zu samples, %g publications, period median %.4f s (%.4f..%.4f), longest "
      "publication on the forwarding thread %.1f us\n",
      received.size(), published, median_s, periods_s.front(), periods_s.back(), publish_max_us);

  // The last pair: traffic ended over 2 s before, so nothing moved since and
  // its counters are those of --stats-json at exit.
  const NetemStatsSample& fwd = received[received.size() - 2];
  const NetemStatsSample& bwd = received.back();
  for (const auto& [name, s] : {std::pair{"forward", &fwd}, std::pair{"backward", &bwd}}) {
    SCOPED_TRACE(name);
    EXPECT_GT(s->samples_in, 1000u);
    EXPECT_EQ(static_cast<double>(s->samples_in), json_number(json, name, "samples"));
    EXPECT_EQ(static_cast<double>(s->forwarded), json_number(json, name, "forwarded"));
    EXPECT_EQ(static_cast<double>(s->dropped), json_number(json, name, "dropped"));
    EXPECT_EQ(static_cast<double>(s->over_limit), json_number(json, name, "over_limit"));
    EXPECT_EQ(static_cast<double>(s->duplicated), json_number(json, name, "duplicated"));
    EXPECT_EQ(static_cast<double>(s->reordered), json_number(json, name, "reordered"));
    EXPECT_EQ(static_cast<double>(s->write_failures), json_number(json, name, "write_failures"));
    EXPECT_EQ(static_cast<double>(s->in_flight), json_number(json, name, "in_flight"));
    EXPECT_EQ(static_cast<double>(s->max_in_flight), json_number(json, name, "max_in_flight"));
    EXPECT_EQ(s->in_flight, 0u);
    EXPECT_EQ(s->delay_count, s->forwarded);
    // --stats-json prints 6 significant digits.
    const double p50 = json_number(json, name, "p50");  // the first p50: added delay
    EXPECT_NEAR(s->added_delay_p50_ms, p50, 1e-5 * p50);
    const double p99 = json_number(json, name, "p99");
    EXPECT_NEAR(s->added_delay_p99_ms, p99, 1e-5 * p99);
  }
  // The impairments themselves, roughly: 10 % loss forward, none back.
  EXPECT_NEAR(static_cast<double>(fwd.dropped) / static_cast<double>(fwd.samples_in), 0.10, 0.03);
  EXPECT_EQ(bwd.dropped, 0u);
  EXPECT_NEAR(fwd.added_delay_p50_ms, 20.0, 2.0);
  EXPECT_NEAR(bwd.added_delay_p50_ms, 5.0, 2.0);
  // The first publication: at once, before anything was forwarded.
  EXPECT_LE(received.front().seq, 3u);
  if (received.front().seq == 1) {
    EXPECT_EQ(received.front().samples_in, 0u);
    EXPECT_TRUE(std::isnan(received.front().added_delay_p50_ms));
  }
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ffteleop::dds
