// Turns what the live loops observe (DDS status counters, safety transitions,
// the peer's silence) into recorded events and one-line notices on stderr.
// Called from the 1 kHz loops: it only compares counters unless something
// changed, and notices only on changes (rare by construction). Nothing here
// allocates or writes to stderr on the loop's path: notices go to a
// live::NoticeQueue, whose own thread prints them (docs/realtime.md). Without
// a queue (tests, offline tools) they are written at once.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/live/notice_queue.hpp"
#include "common/edge/record/recording_writer.hpp"

namespace ffteleop {

class EventMonitor {
 public:
  EventMonitor(RecordingWriter& recording, std::string program,
               live::NoticeQueue* notices = nullptr)
      : recording_(recording), program_(std::move(program)), notices_(notices) {}

  void update(std::int64_t now_ns, const dds::EndpointStatus& status);
  void status_changed(std::int64_t now_ns, const SupervisorOutput& safety);
  void fault(std::int64_t now_ns, std::string_view why);
  void peer_lost(std::int64_t now_ns, std::string_view why);
  void peer_back(std::int64_t now_ns);
  void rejected(std::int64_t now_ns, RejectReason reason);
  // A sample take() flagged (dds::Received::wire_valid false): the event's
  // detail names the field and the value received, e.g. "bad_enum: phase 7".
  // No allocation.
  void rejected_on_wire(std::int64_t now_ns, RejectReason reason, const char* field,
                        std::int64_t wire_value);
  // One line on stderr, "<program>: <line>", through the queue if there is one.
  void notice(std::string_view line) const;

  // Totals on stderr at exit, and the recording's failure if writing it failed.
  // Not for the loop: it flushes the queue first, then writes at once.
  void print_summary(const char* what, const std::uint64_t* rejected_by_reason) const;

  std::uint64_t safe_hold_entries() const { return safe_hold_entries_; }

 private:
  RecordingWriter& recording_;
  std::string program_;
  live::NoticeQueue* notices_;
  dds::EndpointStatus last_{};
  std::uint64_t safe_hold_entries_ = 0;
  std::uint64_t peer_losses_ = 0;
};

// The master's own deadline on the slave's state: fresh states stop for longer
// than the timeout, or the slave's writer loses liveliness, and the slave is
// reported lost; it is reported back when fresh states return.
class SlaveWatch {
 public:
  explicit SlaveWatch(double timeout_s) : timeout_ns_(static_cast<std::int64_t>(timeout_s * 1e9)) {}
  // monotonic_ns times the loss (a wall-clock step neither hides nor fakes
  // one); wall_ns stamps the events.
  void update(std::int64_t monotonic_ns, std::int64_t wall_ns, bool fresh_state,
              const dds::EndpointStatus& status, EventMonitor& monitor);
  void slave_status(std::int64_t now_ns, SlaveStatus status, EventMonitor& monitor);
  bool lost() const { return lost_; }

 private:
  std::int64_t timeout_ns_;
  std::int64_t last_fresh_ns_ = 0;
  bool seen_ = false;
  bool lost_ = false;
  SlaveStatus last_status_ = SlaveStatus::kActive;
  bool have_status_ = false;
};

}  // namespace ffteleop
