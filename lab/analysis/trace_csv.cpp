#include "lab/analysis/trace_csv.hpp"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ffteleop {

const char* TraceCsvWriter::header() {
  // The first seven columns are the public contract; the rest extend it.
  return "t_s,x_m,xdot_mps,fm_n,fc_n,fd_n,fh_n,"
         "xddot_mps2,fc_dot_nps,fd_dot_nps,fd_ddot_nps2,fh_dot_nps,fh_ddot_nps2,"
         "command_seq,phase,s_mps,z_n,alpha_n,p_hat,w_eps_norm,w_alpha_norm,fh_sent_n";
}

TraceCsvWriter::TraceCsvWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write trace: " + std::strerror(errno));
  out_ << header() << '\n';
}

TraceCsvWriter::~TraceCsvWriter() {
  if (out_.is_open()) out_.close();
}

void TraceCsvWriter::on_row(const TraceRow& r) {
  // %.9g keeps every sensor reading's significant digits at a third of %.17g's size.
  char line[640];
  const int n = std::snprintf(
      line, sizeof line,
      "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%llu,%s,%.9g,%.9g,%.9g,"
      "%.9g,%.9g,%.9g,%.9g\n",
      r.t_s, r.slave.position_m, r.slave.velocity_mps, r.slave.measured_force_n,
      r.slave.control_force_n, r.slave.desired.force_n, r.applied_command.force_n,
      r.slave.acceleration_mps2, r.slave.control_force_dot_nps, r.slave.desired.force_dot_nps,
      r.slave.desired.force_ddot_nps2, r.applied_command.force_dot_nps,
      r.applied_command.force_ddot_nps2, static_cast<unsigned long long>(r.applied_command.seq),
      r.applied_command.phase == OperatorPhase::kPush ? "push" : "move", r.controller.s,
      r.controller.z, r.controller.alpha_n, r.controller.p_hat, r.controller.w_eps_norm,
      r.controller.w_alpha_norm, r.operator_output.force_n);
  out_.write(line, n);
}

void TraceCsvWriter::close() {
  out_.close();
  if (out_.fail()) throw std::runtime_error(path_ + ": writing the trace failed");
}

}  // namespace ffteleop
