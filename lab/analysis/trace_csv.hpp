// Writes the slave trajectory as CSV (docs/interfaces.md "Results"): one row per
// control step, SI units, header first. The fixed columns are followed by one
// column per diagnostic the controller declares (backstepping's: s_mps, z_n,
// alpha_n, p_hat, w_eps_norm, w_alpha_norm), then fh_sent_n. Buffered; flush()
// on close.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "common/core/sim/simulator.hpp"

namespace ffteleop {

class TraceCsvWriter final : public TraceObserver {
 public:
  explicit TraceCsvWriter(const std::string& path);  // throws std::runtime_error
  ~TraceCsvWriter() override;
  void on_start(std::span<const DiagnosticSpec> diagnostics) override;
  // The diagnostic columns, for rows that do not come from a Simulator (from a
  // recording); call before the first row.
  void set_diagnostic_names(std::vector<std::string> names);
  void on_row(const TraceRow& row) override;
  void close();  // throws if the data did not all reach the file

  // The header line (no newline) for these diagnostic columns.
  static std::string header(const std::vector<std::string>& diagnostic_names);

 private:
  void write_header();

  std::string path_;
  std::ofstream out_;
  std::vector<std::string> diagnostic_names_;
  bool header_written_ = false;
};

}  // namespace ffteleop
