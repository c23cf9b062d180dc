// Writes the slave trajectory as CSV (docs/interfaces.md "Results"): one row per
// control step, SI units, header first. Buffered; flush() on close.
#pragma once

#include <fstream>
#include <string>

#include "common/core/sim/simulator.hpp"

namespace ffteleop {

class TraceCsvWriter final : public TraceObserver {
 public:
  explicit TraceCsvWriter(const std::string& path);  // throws std::runtime_error
  ~TraceCsvWriter() override;
  void on_row(const TraceRow& row) override;
  void close();  // throws if the data did not all reach the file

  static const char* header();

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace ffteleop
