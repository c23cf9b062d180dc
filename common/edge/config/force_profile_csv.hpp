// Force profiles as CSV files (docs/operator-sources.md, "The CSV format"),
// read into the samples of a ForceProfileSource:
//
//   # comments: lines whose first non-blank character is '#'; blank lines too
//   t_s,force_n[,phase]      the header, columns in any order, each once
//   0.000,0.0000
//   0.001,0.0001,MOVE        phase: MOVE or PUSH (any case); MOVE if absent
//
// t_s in seconds since the run started, strictly increasing; force_n in
// newtons; both finite decimals. Every error is a ConfigError located at
// "<file>:<line>:<column>: " (1-based; the column of the offending field)
// naming the column, the value and what is allowed. Bounds: at most
// kMaxForceProfileRows data rows (10 million: 2.8 hours at 1 kHz, about
// 0.8 GB while the spline is solved) and kMaxForceProfileLine characters a
// line. A UTF-8 byte order mark before the header is skipped.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/core/model/force_profile_source.hpp"

namespace ffteleop {

inline constexpr std::size_t kMaxForceProfileRows = 10'000'000;
inline constexpr std::size_t kMaxForceProfileLine = 4096;

// Throws ConfigError (common/edge/config/scenario_io.hpp).
std::vector<ForceProfileSample> read_force_profile_csv(const std::string& path);

}  // namespace ffteleop
