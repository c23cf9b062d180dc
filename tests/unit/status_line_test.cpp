// The live status line's text (lab/live/status_line.hpp) and the parsing of
// ffteleop-view's ready line (lab/live/live_run.hpp).
#include "lab/live/status_line.hpp"

#include <gtest/gtest.h>

#include "lab/live/live_run.hpp"

namespace ffteleop {
namespace {

StatusSnapshot running() {
  StatusSnapshot s;
  s.label = "tuning";
  s.elapsed_s = 12.04;
  s.duration_s = 60.0;
  s.slave_status = SlaveStatus::kActive;
  s.measured_force_n = 1.234;
  s.round_trip_ms = 201.26;
  s.state_age_s = 0.01;
  s.netem = true;
  s.netem_forward_drops = 0;
  s.netem_backward_drops = 0;
  return s;
}

TEST(StatusLine, AllFields) {
  EXPECT_EQ(format_status_line(running()),
            "tuning  12.0/60.0 s  ACTIVE  Fm 1.23 N  rtt 201.3 ms  netem drops 0/0");
}

TEST(StatusLine, StatusNamesAndNegativeForce) {
  StatusSnapshot s = running();
  s.slave_status = SlaveStatus::kSafeHold;
  s.measured_force_n = -0.5;
  s.netem_forward_drops = 17;
  s.netem_backward_drops = 3;
  EXPECT_EQ(format_status_line(s),
            "tuning  12.0/60.0 s  SAFE_HOLD  Fm -0.50 N  rtt 201.3 ms  netem drops 17/3");
  s.slave_status = SlaveStatus::kFault;
  EXPECT_NE(format_status_line(s).find("  FAULT  "), std::string::npos);
}

TEST(StatusLine, BeforeAnyStateAndBeforeNetemStatistics) {
  StatusSnapshot s = running();
  s.elapsed_s = 0.1;
  s.slave_status.reset();
  s.round_trip_ms.reset();
  s.netem_forward_drops.reset();
  s.netem_backward_drops.reset();
  EXPECT_EQ(format_status_line(s),
            "tuning  0.1/60.0 s  waiting for the slave's state  netem drops -/-");
}

TEST(StatusLine, NoCommandEchoedYetHasNoRoundTrip) {
  StatusSnapshot s = running();
  s.round_trip_ms.reset();
  s.netem = false;
  EXPECT_EQ(format_status_line(s), "tuning  12.0/60.0 s  ACTIVE  Fm 1.23 N");
}

TEST(StatusLine, StaleStateSaysHowOld) {
  StatusSnapshot s = running();
  s.state_age_s = 1.4;
  EXPECT_EQ(format_status_line(s).find("old"), std::string::npos);
  s.state_age_s = 3.25;
  EXPECT_EQ(format_status_line(s),
            "tuning  12.0/60.0 s  ACTIVE  Fm 1.23 N  rtt 201.3 ms  (state 3.2 s old)  netem drops "
            "0/0");
}

TEST(StatusLine, ElapsedOnlyWithoutWatcher) {
  StatusSnapshot s = running();
  s.watching = false;
  s.label = "tuning|one_way_ms=50";
  EXPECT_EQ(format_status_line(s), "tuning|one_way_ms=50  12.0/60.0 s");
}

TEST(StatusLine, NoControlCharacters) {
  for (const std::string& line : {format_status_line(running()), format_status_line({})}) {
    for (const char c : line) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << line;
  }
}

TEST(ViewReadyLine, Parses) {
  const auto a = parse_view_ready_line(
      "ffteleop-view: http://127.0.0.1:8765/ (Foxglove WebSocket ws://127.0.0.1:8765)");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->http_url, "http://127.0.0.1:8765/");
  EXPECT_EQ(a->ws_url, "ws://127.0.0.1:8765");
  const auto b = parse_view_ready_line(
      "ffteleop-view: http://10.0.0.2:40123/ (Foxglove WebSocket ws://10.0.0.2:40123)");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->ws_url, "ws://10.0.0.2:40123");
}

TEST(ViewReadyLine, RejectsOtherLines) {
  for (const char* line :
       {"", "ffteleop-view: error: port 8765 in use", "ffteleop-view: http://127.0.0.1:8765/",
        "ffteleop-view: http://127.0.0.1:8765/ (Foxglove WebSocket ws://x",
        "ffteleop-view: http://127.0.0.1:8765/ (Foxglove WebSocket http://x)",
        "note ffteleop-view: http://a/ (Foxglove WebSocket ws://a)"}) {
    EXPECT_FALSE(parse_view_ready_line(line)) << line;
  }
}

}  // namespace
}  // namespace ffteleop
