// ffteleop: the lab. Subcommands share one error convention: a one-line
// reason on stderr and a non-zero exit.
#include <boost/program_options/errors.hpp>
#include <cstring>
#include <exception>
#include <iostream>
#include <string_view>

#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "lab/commands/export_command.hpp"
#include "lab/commands/report_command.hpp"
#include "lab/commands/run_command.hpp"
#include "lab/commands/sim_command.hpp"
#include "lab/commands/sweep_command.hpp"
#include "lab/commands/tune_command.hpp"

namespace {

constexpr const char* kUsage =
    "Usage: ffteleop <command> [options]\n"
    "\n"
    "Commands:\n"
    "  sim      offline, deterministic simulation of the paper scenario; --report writes\n"
    "           the reproduction report (claims, metrics, figures)\n"
    "  run      the live experiment on localhost: ffteleop-slave and ffteleop-master as\n"
    "           separate processes over Fast DDS, then the live report\n"
    "  sweep    an experiment file's points (delay, jitter, loss, any parameter) offline\n"
    "           in parallel or live; resumable; CSV, JSON Lines, summary figures, report\n"
    "  tune     search an experiment file's scenario parameters (NLopt) for the best\n"
    "           objective (metrics, the paper's claims), offline on all cores; resumable\n"
    "  report   recordings of live runs, or a sweep folder -> report.md and report.html\n"
    "  export   recordings of live runs -> an MCAP file (Foxglove) and/or CSV files\n"
    "\n"
    "Run 'ffteleop <command> --help' for a command's options.\n"
    "Options: --help, --version\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "--version") {
    std::cout << "ffteleop " << ffteleop::kVersion << "\n";
    return 0;
  }
  try {
    if (command == "sim") return ffteleop::run_sim_command(argc - 1, argv + 1);
    if (command == "run") return ffteleop::run_run_command(argc - 1, argv + 1);
    if (command == "sweep") return ffteleop::run_sweep_command(argc - 1, argv + 1);
    if (command == "tune") return ffteleop::run_tune_command(argc - 1, argv + 1);
    if (command == "report") return ffteleop::run_report_command(argc - 1, argv + 1);
    if (command == "export") return ffteleop::run_export_command(argc - 1, argv + 1);
    std::cerr << "ffteleop: unknown command '" << command << "' (try 'ffteleop --help')\n";
    return 2;
  } catch (const ffteleop::ConfigError& e) {
    std::cerr << "ffteleop " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const boost::program_options::error& e) {
    std::cerr << "ffteleop " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ffteleop " << command << ": " << e.what() << "\n";
    return 1;
  }
}
