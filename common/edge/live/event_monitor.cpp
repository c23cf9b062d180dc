#include "common/edge/live/event_monitor.hpp"

#include <cstdio>
#include <iostream>

namespace ffteleop {

namespace {

const char* cause_name(HoldCause c) {
  switch (c) {
    case HoldCause::kNone:
      return "";
    case HoldCause::kNeverReceived:
      return "no command received yet";
    case HoldCause::kTimeout:
      return "commands stopped (watchdog)";
    case HoldCause::kDeadline:
      return "DDS deadline missed";
    case HoldCause::kLiveliness:
      return "command writer lost liveliness";
  }
  return "?";
}

}  // namespace

void EventMonitor::notice(std::string_view line) const {
  if (notices_ != nullptr) {
    notices_->push(line);
    return;
  }
  std::cerr << program_ << ": " << line << std::endl;
}

void EventMonitor::update(std::int64_t now_ns, const dds::EndpointStatus& s) {
  if (s.deadline_missed_total != last_.deadline_missed_total) {
    recording_.event(now_ns, EventKind::kDeadlineMissed,
                     static_cast<double>(s.deadline_missed_total - last_.deadline_missed_total),
                     "");
  }
  if (s.liveliness_lost_total != last_.liveliness_lost_total) {
    recording_.event(now_ns, EventKind::kLivelinessLost, s.alive_writers, "");
  }
  if (s.alive_writers > last_.alive_writers) {
    recording_.event(now_ns, EventKind::kLivelinessRecovered, s.alive_writers, "");
  }
  if (s.matched != last_.matched) {
    recording_.event(now_ns,
                     s.matched > last_.matched ? EventKind::kPeerMatched : EventKind::kPeerLost,
                     s.matched, "matched endpoints");
  }
  last_ = s;
}

void EventMonitor::status_changed(std::int64_t now_ns, const SupervisorOutput& safety) {
  recording_.event(now_ns, EventKind::kStatusChanged, static_cast<double>(safety.status),
                   cause_name(safety.cause));
  if (safety.status == SlaveStatus::kSafeHold) ++safe_hold_entries_;
  char line[160];
  if (safety.status != SlaveStatus::kActive) {
    std::snprintf(line, sizeof line, "status %s: %s", slave_status_name(safety.status),
                  cause_name(safety.cause));
  } else {
    std::snprintf(line, sizeof line, "status %s", slave_status_name(safety.status));
  }
  notice(line);
}

void EventMonitor::fault(std::int64_t now_ns, std::string_view why) {
  recording_.event(now_ns, EventKind::kStatusChanged, static_cast<double>(SlaveStatus::kFault),
                   why);
  char line[live::NoticeQueue::kLineCapacity];
  std::snprintf(line, sizeof line, "status FAULT: %.*s", static_cast<int>(why.size()), why.data());
  notice(line);
}

void EventMonitor::peer_lost(std::int64_t now_ns, std::string_view why) {
  ++peer_losses_;
  recording_.event(now_ns, EventKind::kPeerLost, 0.0, why);
  char line[live::NoticeQueue::kLineCapacity];
  std::snprintf(line, sizeof line, "slave lost: %.*s", static_cast<int>(why.size()), why.data());
  notice(line);
}

void EventMonitor::peer_back(std::int64_t now_ns) {
  recording_.event(now_ns, EventKind::kPeerMatched, 1.0, "fresh states again");
  notice("slave back");
}

void EventMonitor::rejected(std::int64_t now_ns, RejectReason reason) {
  recording_.event(now_ns, EventKind::kSampleRejected, static_cast<double>(reason),
                   reject_reason_name(reason));
}

void EventMonitor::rejected_on_wire(std::int64_t now_ns, RejectReason reason, const char* field,
                                    std::int64_t wire_value) {
  char detail[96];
  const std::string_view name = reject_reason_name(reason);
  std::snprintf(detail, sizeof detail, "%.*s: %s %lld", static_cast<int>(name.size()), name.data(),
                field, static_cast<long long>(wire_value));
  recording_.event(now_ns, EventKind::kSampleRejected, static_cast<double>(reason), detail);
}

void EventMonitor::print_summary(const char* what, const std::uint64_t* rejected) const {
  if (notices_ != nullptr) notices_->flush();  // the loop's notices come first
  std::string line = std::string(what) + ": accepted " + std::to_string(rejected[0]);
  for (int r = 1; r < kRejectReasonCount; ++r) {
    line += ", " + std::string(reject_reason_name(static_cast<RejectReason>(r))) + " " +
            std::to_string(rejected[r]);
  }
  line += "; DDS deadline misses " + std::to_string(last_.deadline_missed_total) + ", safe holds " +
          std::to_string(safe_hold_entries_) + ", peer losses " + std::to_string(peer_losses_) +
          ", recording drops " + std::to_string(recording_.dropped());
  std::cerr << program_ << ": " << line << std::endl;
  if (recording_.failed()) {
    std::cerr << program_ << ": recording " << recording_.path()
              << " is incomplete: writing it failed: " << recording_.error() << std::endl;
  }
}

void SlaveWatch::update(std::int64_t monotonic_ns, std::int64_t wall_ns, bool fresh,
                        const dds::EndpointStatus& status, EventMonitor& monitor) {
  if (fresh) {
    last_fresh_ns_ = monotonic_ns;
    if (lost_) monitor.peer_back(wall_ns);
    lost_ = false;
    seen_ = true;
    return;
  }
  if (!seen_ || lost_) return;
  if (status.alive_writers == 0) {
    lost_ = true;
    monitor.peer_lost(wall_ns, "state writer lost liveliness");
  } else if (monotonic_ns - last_fresh_ns_ > timeout_ns_) {
    lost_ = true;
    char why[64];
    std::snprintf(why, sizeof why, "no state for %lld ms",
                  static_cast<long long>((monotonic_ns - last_fresh_ns_) / 1000000));
    monitor.peer_lost(wall_ns, why);
  }
}

void SlaveWatch::slave_status(std::int64_t now_ns, SlaveStatus status, EventMonitor& monitor) {
  if (have_status_ && status == last_status_) return;
  (void)now_ns;
  if (have_status_) {
    char line[64];
    std::snprintf(line, sizeof line, "slave reports %s", slave_status_name(status));
    monitor.notice(line);
  }
  last_status_ = status;
  have_status_ = true;
}

}  // namespace ffteleop
