// One live run on localhost: ffteleop-slave, ffteleop-netem (with an
// impairment) and ffteleop-master as child processes of a ProcessGroup, until
// the master has driven the whole scenario. Used by `ffteleop run` and
// `ffteleop sweep --live`.
#pragma once

#include <optional>
#include <string>

#include "common/core/control/controller.hpp"
#include "common/core/scenario/scenario.hpp"
#include "lab/live/link_impairments.hpp"
#include "lab/live/process_group.hpp"
#include "lab/report/live_report.hpp"

namespace ffteleop {

struct LiveSettings {
  int domain_id = 0;  // the master side; with netem the slave side is domain_id + 1
  bool rt = false;
  double extra_timeout_s = 60.0;        // beyond the master's duration
  std::optional<LinkImpairments> link;  // nullopt: master and slave direct
  std::string secure_dir;               // DDS Security for all three; empty: off
  // The status line on stderr while the run lasts (lab/live/run_status.hpp);
  // the caller sets it only when stderr is a terminal.
  bool status = false;
  std::string status_label;  // its first word; empty: the controller
  // After the run: DIR/run.mcap from the two recordings (a failure is
  // reported on stderr, the run's results are kept).
  bool mcap = false;
};

// ffteleop-view beside live runs (docs/view.md "Server"): a reader of the
// run's DDS domains serving plots, never in the real-time path.
struct ViewSettings {
  int port = 8765;  // 0: ephemeral
  int master_domain = 0;
  std::optional<int> slave_domain;  // netem between
  std::string secure_dir;           // DDS Security (the view identity in it)
  std::string log_path;             // the view's stdout and stderr
  std::string stats_json;           // --stats-json; empty: none
  double ready_timeout_s = 30.0;
};

struct ViewAddress {
  std::string http_url;  // "http://127.0.0.1:8765/"
  std::string ws_url;    // "ws://127.0.0.1:8765"
};

// The view's ready line, "ffteleop-view: http://ADDR:PORT/ (Foxglove
// WebSocket ws://ADDR:PORT)"; nullopt for any other line.
std::optional<ViewAddress> parse_view_ready_line(const std::string& line);

// Starts ffteleop-view in `group` and waits for its ready line. Give the view
// a group of its own: run_live() stops every child of its group after each
// run, and the view stays up across runs (stop it with group.stop_all()).
// Throws std::runtime_error (the view's last line and log named) when it
// exits or is not ready in time, or the group is interrupted; it is stopped.
ViewAddress start_view(const ViewSettings& settings, ProcessGroup& group);

// Stops the view; a non-zero exit is reported on stderr (the runs are kept).
void stop_view(ProcessGroup& group);

// `ffteleop-view` etc. beside `ffteleop` (build/bin, <prefix>/bin), else the name (PATH).
std::string sibling_executable(const std::string& name);

// Writes scenario.pbtxt, the recordings, netem.json and the logs into `dir`;
// slave.rec and master.rec already there (an earlier run into the same
// folder) are removed first.
// Throws std::runtime_error when a child fails (its last line and log named),
// the run overruns, or the group is interrupted (every child stopped first).
LiveRun run_live(const LiveSettings& settings, const Scenario& scenario,
                 const std::string& controller, const std::string& dir, ProcessGroup& group);

}  // namespace ffteleop
