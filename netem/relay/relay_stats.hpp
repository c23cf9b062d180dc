// How ffteleop-netem reports a direction's statistics: one human line (every
// few seconds and at exit) and a JSON object (--stats-json, for scripts).
#pragma once

#include <string>

#include "common/edge/dds/netem_stats_sample.hpp"
#include "netem/relay/relay_link.hpp"

namespace ffteleop::netem {

// "forward: 5000 in, 5000 out, 0 dropped, 0 over limit, 0 duplicated, 0
//  reordered, 100 in flight | added p50 100.01 ms p99 100.05 ms ... | late ..."
// (dropped: by the loss model; over limit: copies refused by a full queue)
std::string stats_line(const std::string& direction, const RelayLinkStats& stats,
                       std::size_t in_flight);

// {"samples": ..., "over_limit": ..., "added_delay_ms": {"p50": ...}, "release_error_us": {...}}
std::string stats_json(const RelayLinkStats& stats, std::size_t in_flight);

// The counters and delay figures of a direction into `out` (ffteleop/netem_stats,
// idl/ffteleop.idl): the same numbers as stats_json(), over the run so far;
// the delay quantiles NaN while no copy was released. Leaves the identity,
// stamps, direction and spec to the caller. Allocates nothing.
void fill_stats_sample(const RelayLinkStats& stats, std::size_t in_flight,
                       dds::NetemStatsSample& out);

}  // namespace ffteleop::netem
