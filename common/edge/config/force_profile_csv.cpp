#include "common/edge/config/force_profile_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string_view>

#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {

namespace {

std::string_view trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

struct Field {
  std::string_view text;   // trimmed
  std::size_t column = 1;  // 1-based character column of the field's start
};

// Splits at commas; no quoting (no field of this format needs it).
void split(std::string_view line, std::vector<Field>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view raw = line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const std::size_t lead = raw.find_first_not_of(" \t");
    out.push_back({trim(raw), start + (lead == std::string_view::npos ? 0 : lead) + 1});
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return u;
}

}  // namespace

std::vector<ForceProfileSample> read_force_profile_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path + ": cannot open the force profile (" +
                      std::string(std::strerror(errno)) + ")");
  }
  auto fail = [&](std::size_t line, std::size_t column, const std::string& what) -> void {
    throw ConfigError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                      what);
  };

  std::vector<ForceProfileSample> samples;
  std::vector<Field> fields;
  int col_t = -1, col_f = -1, col_phase = -1;
  std::size_t columns = 0;
  bool have_header = false;
  std::size_t previous_line = 0;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    // A UTF-8 byte order mark (spreadsheets write one) is not part of the header.
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.size() > kMaxForceProfileLine) {
      fail(number, kMaxForceProfileLine + 1,
           "line longer than " + std::to_string(kMaxForceProfileLine) +
               " characters (a CSV of t_s,force_n[,phase] is allowed)");
    }
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    split(line, fields);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string_view name = fields[i].text;
        int* slot = name == "t_s"       ? &col_t
                    : name == "force_n" ? &col_f
                    : name == "phase"   ? &col_phase
                                        : nullptr;
        if (slot == nullptr) {
          fail(number, fields[i].column,
               "header column '" + std::string(name) +
                   "': unknown (allowed: t_s, force_n and optionally phase)");
        }
        if (*slot >= 0) {
          fail(number, fields[i].column, "header column '" + std::string(name) + "' appears twice");
        }
        *slot = static_cast<int>(i);
      }
      if (col_t < 0 || col_f < 0) {
        fail(number, 1,
             std::string("header: missing column '") + (col_t < 0 ? "t_s" : "force_n") +
                 "' (the header is t_s,force_n with an optional phase column)");
      }
      columns = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != columns) {
      fail(number, fields.size() > columns ? fields[columns].column : line.size() + 1,
           std::to_string(fields.size()) + " fields, the header has " + std::to_string(columns));
    }
    if (samples.size() == kMaxForceProfileRows) {
      fail(
          number, 1,
          "more than " + std::to_string(kMaxForceProfileRows) + " data rows (the allowed maximum)");
    }
    ForceProfileSample s;
    auto number_of = [&](int col, const char* name) {
      const Field& f = fields[static_cast<std::size_t>(col)];
      const std::string value(f.text);
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || end != value.c_str() + value.size()) {
        fail(number, f.column,
             std::string("column ") + name + " = '" + value + "': not a number (a finite decimal)");
      }
      if (!std::isfinite(v)) {
        // strtod accepts inf and nan, and overflows to ±HUGE_VAL.
        fail(number, f.column,
             std::string("column ") + name + " = '" + value +
                 "': not finite (a finite decimal is allowed)");
      }
      return v;
    };
    s.t_s = number_of(col_t, "t_s");
    s.force_n = number_of(col_f, "force_n");
    if (col_phase >= 0) {
      const Field& f = fields[static_cast<std::size_t>(col_phase)];
      const std::string p = upper(f.text);
      if (p == "MOVE") {
        s.phase = OperatorPhase::kMove;
      } else if (p == "PUSH") {
        s.phase = OperatorPhase::kPush;
      } else {
        fail(number, f.column,
             "column phase = '" + std::string(f.text) + "': allowed are MOVE and PUSH");
      }
    }
    if (!samples.empty() && !(s.t_s > samples.back().t_s)) {
      fail(number, fields[static_cast<std::size_t>(col_t)].column,
           "column t_s = '" + std::string(fields[static_cast<std::size_t>(col_t)].text) +
               "': not after line " + std::to_string(previous_line) +
               "'s t_s (t must increase strictly)");
    }
    samples.push_back(s);
    previous_line = number;
  }
  if (in.bad()) throw ConfigError(path + ": read error");
  if (!have_header) {
    throw ConfigError(path + ":" + std::to_string(number + 1) +
                      ":1: empty force profile: no header (t_s,force_n[,phase]) and no rows");
  }
  if (samples.empty()) {
    throw ConfigError(path + ":" + std::to_string(number + 1) +
                      ":1: no data rows after the header (at least one is needed)");
  }
  return samples;
}

}  // namespace ffteleop
