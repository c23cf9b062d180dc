// stall_evidence [--threshold-ms MS] PATH...: reads every *.rec under each
// PATH (a directory, searched recursively, or a recording) and prints each
// stall of a 1 kHz loop longer than MS (default 20): a LOOP_OVERRUN event of
// more than MS, or a gap of more than MS between consecutive slave steps or
// commands sent (tests/support/stall_evidence.hpp). A recording cut short is
// read up to its last complete record; one that cannot be read at all is
// reported, and is not evidence. Stalls the test injected on purpose
// (injected_pauses.txt beside the recording) are listed, and are not
// evidence either.
//
// Output lines start with "stall: " (evidence), "injected: ", "unreadable: "
// or "cut: ", then one summary line. Exit status: 0 evidence found, 1 none,
// 2 error (bad arguments, a missing PATH, a bad injected_pauses.txt).
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/edge/record/recording_reader.hpp"
#include "tests/support/stall_evidence.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ffteleop;
using namespace ffteleop::testing;

constexpr const char* kUsage =
    "usage: stall_evidence [--threshold-ms MS] PATH...\n"
    "Prints each stall of more than MS ms (default 20) in the *.rec recordings under\n"
    "each PATH. Exit status: 0 stalls found, 1 none, 2 error.\n";

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<InjectedPause> pauses_beside(const fs::path& recording,
                                         std::map<fs::path, std::vector<InjectedPause>>& cache) {
  const fs::path dir = recording.parent_path();
  auto it = cache.find(dir);
  if (it != cache.end()) return it->second;
  std::vector<InjectedPause> pauses;
  const fs::path file = dir / kInjectedPausesFile;
  if (fs::exists(file)) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    try {
      pauses = parse_injected_pauses(text.str());
    } catch (const std::invalid_argument& e) {
      throw Error(file.string() + ": " + e.what());
    }
  }
  return cache.emplace(dir, std::move(pauses)).first->second;
}

int run(int argc, char** argv) {
  std::int64_t threshold_ns = kDefaultStallThresholdNs;
  std::vector<fs::path> roots;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--threshold-ms") {
      if (i + 1 >= argc) throw Error("--threshold-ms needs a value");
      char* end = nullptr;
      const double ms = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(ms >= 0) || ms > 1e9) {
        throw Error(std::string("--threshold-ms: not a number of milliseconds: ") + argv[i]);
      }
      threshold_ns = static_cast<std::int64_t>(ms * 1e6);
    } else if (!arg.empty() && arg[0] == '-') {
      throw Error("unknown option " + arg);
    } else {
      roots.emplace_back(arg);
    }
  }
  if (roots.empty()) throw Error("no PATH given");

  std::vector<fs::path> recordings;
  for (const fs::path& root : roots) {
    std::error_code ec;
    if (fs::is_regular_file(root, ec)) {
      recordings.push_back(root);
    } else if (fs::is_directory(root, ec)) {
      for (auto it = fs::recursive_directory_iterator(root, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->path().extension() == ".rec" && it->is_regular_file(ec)) {
          recordings.push_back(it->path());
        }
      }
      if (ec) throw Error(root.string() + ": " + ec.message());
    } else {
      throw Error(root.string() + ": no such file or directory");
    }
  }
  std::sort(recordings.begin(), recordings.end());

  std::map<fs::path, std::vector<InjectedPause>> pauses;
  std::size_t evidence = 0;
  std::size_t unreadable = 0;
  for (const fs::path& file : recordings) {
    Recording r;
    try {
      r = read_recording(file.string());
    } catch (const std::exception& e) {
      std::cout << "unreadable: " << file.string() << ": " << e.what() << "\n";
      ++unreadable;
      continue;
    }
    if (r.stop != ReadStop::kEndOfFile) {
      std::cout << "cut: " << file.string() << ": " << read_stop_name(r.stop) << " at byte "
                << r.stop_offset << "; its " << r.records_read << " complete records were read\n";
    }
    std::vector<Stall> injected;
    const std::vector<Stall> stalls =
        drop_injected(find_stalls(r, threshold_ns), file.filename().string(),
                      pauses_beside(file, pauses), &injected);
    for (const Stall& s : stalls) {
      std::cout << "stall: " << format_stall(file.string(), r.header, s) << "\n";
    }
    for (const Stall& s : injected) {
      std::cout << "injected: " << format_stall(file.string(), r.header, s)
                << " overlaps a pause the test caused: not evidence\n";
    }
    evidence += stalls.size();
  }
  std::ostringstream summary;
  summary << "stall_evidence: " << evidence << " stall(s) above "
          << static_cast<double>(threshold_ns) * 1e-6 << " ms in " << recordings.size()
          << " recording(s)";
  if (unreadable > 0) summary << " (" << unreadable << " unreadable)";
  std::cout << summary.str() << "\n";
  return evidence > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Error& e) {
    std::cerr << "stall_evidence: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "stall_evidence: " << e.what() << "\n";
    return 2;
  }
}
