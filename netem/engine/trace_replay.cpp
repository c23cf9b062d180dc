#include "netem/engine/trace_replay.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <system_error>

namespace ffteleop::netem {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

struct Header {
  std::size_t fields = 0;
  std::size_t delay = 0;
  std::string delay_name;
  double delay_scale_ns = 0.0;
  std::optional<std::size_t> lost;
};

class TraceParser {
 public:
  explicit TraceParser(const std::string& name) : name_(name) {}

  Trace run(std::string_view csv) {
    Trace trace{name_, {}};
    std::size_t start = 0;
    while (start < csv.size()) {
      auto end = csv.find('\n', start);
      if (end == std::string_view::npos) end = csv.size();
      ++line_;
      const std::string_view line = trim(csv.substr(start, end - start));
      start = end + 1;
      if (line.empty() || line.front() == '#') continue;
      if (!header_) {
        header_ = header(line);
      } else {
        trace.samples.push_back(row(line));
      }
    }
    if (trace.samples.empty()) {
      throw TraceError("netem trace " + name_ +
                       ": no samples: expected a header (delay_ms,lost) and at least one row");
    }
    return trace;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw TraceError("netem trace " + name_ + ":" + std::to_string(line_) + ": " + problem);
  }

  Header header(std::string_view line) const {
    static constexpr struct {
      std::string_view name;
      double scale_ns;
    } kDelayColumns[] = {{"delay_ms", 1e6}, {"delay_us", 1e3}, {"delay_ns", 1.0}};
    Header h;
    const auto fields = split_fields(line);
    h.fields = fields.size();
    bool have_delay = false;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      for (const auto& column : kDelayColumns) {
        if (fields[i] != column.name) continue;
        if (have_delay)
          fail("expected one delay column, found " + h.delay_name + " and " +
               std::string(column.name));
        have_delay = true;
        h.delay = i;
        h.delay_name = column.name;
        h.delay_scale_ns = column.scale_ns;
      }
      if (fields[i] == "lost") {
        if (h.lost) fail("expected one lost column");
        h.lost = i;
      }
    }
    if (!have_delay) {
      fail(
          "expected a header naming a delay column (delay_ms, delay_us or delay_ns) and "
          "optionally lost, as in delay_ms,lost; found '" +
          std::string(line) + "'");
    }
    return h;
  }

  TraceSample row(std::string_view line) const {
    const auto fields = split_fields(line);
    if (fields.size() != header_->fields) {
      fail("expected " + std::to_string(header_->fields) + " fields as in the header, found " +
           std::to_string(fields.size()));
    }
    TraceSample sample;
    if (header_->lost) {
      const std::string_view lost = fields[*header_->lost];
      if (lost == "1" || lost == "true") {
        sample.lost = true;
      } else if (!(lost == "0" || lost == "false" || lost.empty())) {
        fail("lost = " + std::string(lost) + ": expected 0 or 1");
      }
    }
    const std::string_view delay = fields[header_->delay];
    if (delay.empty() && sample.lost) return sample;
    double value = 0.0;
    const auto result = std::from_chars(delay.data(), delay.data() + delay.size(), value);
    if (delay.empty() || result.ec != std::errc() || result.ptr != delay.data() + delay.size() ||
        !std::isfinite(value)) {
      fail(header_->delay_name + " = " + std::string(delay) + ": expected a number");
    }
    if (value < 0.0) fail(header_->delay_name + " = " + std::string(delay) + ": must be >= 0");
    const double ns = value * header_->delay_scale_ns;
    if (ns > 1e15) fail(header_->delay_name + " = " + std::string(delay) + ": must be <= 1e6 s");
    sample.delay_ns = std::llround(ns);
    return sample;
  }

  const std::string& name_;
  std::size_t line_ = 0;
  std::optional<Header> header_;
};

std::string file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISSOCK(mode)) return "a socket";
  return "another kind of file";
}

void load_into(ImpairmentSpec& spec, std::map<std::string, std::shared_ptr<const Trace>>& cache) {
  if (!spec.trace || spec.trace->data) return;
  auto& cached = cache[spec.trace->path];
  if (!cached) cached = std::make_shared<const Trace>(load_trace(spec.trace->path));
  spec.trace->data = cached;
}

}  // namespace

Trace parse_trace(std::string_view csv, const std::string& name) {
  return TraceParser(name).run(csv);
}

Trace load_trace(const std::string& path) {
  const auto fail = [&path](const std::string& problem) {
    throw TraceError("netem trace " + path + ": " + problem);
  };
  // O_NONBLOCK: opening a FIFO must not wait for a writer.
  struct File {
    int fd;
    ~File() {
      if (fd >= 0) ::close(fd);
    }
  } file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  const int fd = file.fd;
  if (fd < 0) fail(std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::string("cannot read: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) fail("not a regular file (" + file_kind(st.st_mode) + ")");
  const std::string too_big = "larger than " + std::to_string(kMaxTraceBytes >> 20) + " MiB (" +
                              std::to_string(kMaxTraceBytes) + " bytes), the limit for a trace";
  if (static_cast<std::uint64_t>(st.st_size) > kMaxTraceBytes) fail(too_big);
  // One byte more than allowed tells a file that grew since fstat.
  std::string text(static_cast<std::size_t>(st.st_size) + 1, '\0');
  std::size_t used = 0;
  while (used < text.size()) {
    const ssize_t n = ::read(fd, text.data() + used, text.size() - used);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(std::string("cannot read: ") + std::strerror(errno));
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
    if (used > kMaxTraceBytes) fail(too_big);
    if (used == text.size()) text.resize(std::min(text.size() * 2, kMaxTraceBytes + 1));
  }
  text.resize(used);
  return parse_trace(text, path);
}

void load_traces(ImpairmentSpec& spec) {
  std::map<std::string, std::shared_ptr<const Trace>> cache;
  load_into(spec, cache);
}

void load_traces(Schedule& schedule) {
  std::map<std::string, std::shared_ptr<const Trace>> cache;
  for (ScheduleStep& step : schedule.steps) load_into(step.spec, cache);
}

}  // namespace ffteleop::netem
