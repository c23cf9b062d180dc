#include "netem/engine/trace_replay.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TraceError("netem trace " + path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw TraceError("netem trace " + path + ": cannot read: " + std::strerror(errno));
  return parse_trace(text.str(), path);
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
