// ffteleop-view's --stats-json (docs/view.md "Server"): the counters at exit.
#pragma once

#include <string>
#include <vector>

#include "view/dds_sources.hpp"
#include "view/server/foxglove_server.hpp"

namespace ffteleop::view {

// {"channels": {"/slave/state": {"id": 4, "received": N, "published": N,
//  "rejected": N, "matched": N}, ...}, "server": {<ServerStats fields>},
//  "stop_signal": S, "run_s": T} on one line.
std::string stats_json(const std::vector<ChannelCount>& channels, const ServerStats& server,
                       int stop_signal, double run_s);

}  // namespace ffteleop::view
