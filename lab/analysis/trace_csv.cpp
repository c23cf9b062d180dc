#include "lab/analysis/trace_csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ffteleop {

std::string TraceCsvWriter::header(const std::vector<std::string>& diagnostic_names) {
  // The first seven columns are the public contract; the rest extend it.
  std::string h =
      "t_s,x_m,xdot_mps,fm_n,fc_n,fd_n,fh_n,"
      "xddot_mps2,fc_dot_nps,fd_dot_nps,fd_ddot_nps2,fh_dot_nps,fh_ddot_nps2,"
      "command_seq,phase";
  for (const std::string& name : diagnostic_names) h += "," + name;
  return h + ",fh_sent_n,xdot_shown_mps,hand_x_m,master_w_j,slave_w_j,dissipated_j";
}

TraceCsvWriter::TraceCsvWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write trace: " + std::strerror(errno));
}

TraceCsvWriter::~TraceCsvWriter() {
  if (out_.is_open()) out_.close();
}

void TraceCsvWriter::on_start(std::span<const DiagnosticSpec> diagnostics) {
  std::vector<std::string> names;
  for (const DiagnosticSpec& d : diagnostics) names.emplace_back(d.name);
  set_diagnostic_names(std::move(names));
}

void TraceCsvWriter::set_diagnostic_names(std::vector<std::string> names) {
  if (header_written_) throw std::logic_error(path_ + ": trace columns set after the first row");
  diagnostic_names_ = std::move(names);
}

void TraceCsvWriter::write_header() {
  out_ << header(diagnostic_names_) << '\n';
  header_written_ = true;
}

void TraceCsvWriter::on_row(const TraceRow& r) {
  if (!header_written_) write_header();
  // %.9g keeps every sensor reading's significant digits at a third of %.17g's size.
  char line[1024];
  int n = std::snprintf(
      line, sizeof line, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%llu,%s",
      r.t_s, r.slave.position_m, r.slave.velocity_mps, r.slave.measured_force_n,
      r.slave.control_force_n, r.slave.desired.force_n, r.applied_command.force_n,
      r.slave.acceleration_mps2, r.slave.control_force_dot_nps, r.slave.desired.force_dot_nps,
      r.slave.desired.force_ddot_nps2, r.applied_command.force_dot_nps,
      r.applied_command.force_ddot_nps2, static_cast<unsigned long long>(r.applied_command.seq),
      r.applied_command.phase == OperatorPhase::kPush ? "push" : "move");
  // One value per declared column: missing values (a recording cut short of
  // them) are empty cells, extra ones are dropped.
  for (std::size_t i = 0; i < diagnostic_names_.size(); ++i) {
    if (i < r.diagnostics.size()) {
      n += std::snprintf(line + n, sizeof line - n, ",%.9g", r.diagnostics[i]);
    } else {
      n += std::snprintf(line + n, sizeof line - n, ",");
    }
  }
  n += std::snprintf(line + n, sizeof line - n, ",%.9g", r.operator_output.force_n);
  // The passivity layer's view (docs/passivity.md): empty where not known.
  for (const double v : {r.displayed_velocity_mps, r.hand_position_m, r.master_observed_j,
                         r.slave_observed_j, r.dissipated_j}) {
    n += std::isnan(v) ? std::snprintf(line + n, sizeof line - n, ",")
                       : std::snprintf(line + n, sizeof line - n, ",%.9g", v);
  }
  n += std::snprintf(line + n, sizeof line - n, "\n");
  out_.write(line, n);
}

void TraceCsvWriter::close() {
  if (!header_written_) write_header();
  out_.close();
  if (out_.fail()) throw std::runtime_error(path_ + ": writing the trace failed");
}

}  // namespace ffteleop
