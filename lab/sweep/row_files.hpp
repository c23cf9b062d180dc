// The line formats of a results store (results.csv, results.jsonl) as
// files: complete lines only, a row's index, key and digest, writes that
// throw. Shared by the sweep's store (sweep_results.hpp) and the tune's
// (lab/tune/tune_store.hpp), which keep their rows in the same format.
#pragma once

#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffteleop::row_files {

// Columns outside quotes, for telling a complete CSV row from a cut one (0:
// an unterminated quote).
std::size_t csv_columns(const std::string& line);

// The file's complete lines: a last line without its newline was cut by a
// crash and is left out. A missing file has none.
std::vector<std::string> complete_lines(const std::string& path);

struct ParsedRow {
  std::size_t index = 0;
  std::string key, digest, rest;  // rest: the row without its index
};

// "N,key,digest,..." (keys and digests hold no ',' or '"').
std::optional<ParsedRow> parse_csv_row(const std::string& line);

// {"index": N, "key": "K", "digest": "D", ...}
std::optional<ParsedRow> parse_json_row(const std::string& line);

// fopen, or std::runtime_error "PATH: cannot open: REASON".
std::FILE* open_or_throw(const std::string& path, const char* mode);

// All of `text` written and flushed, or std::runtime_error "PATH: cannot write: REASON".
void write_or_throw(std::FILE* f, std::string_view text, const std::string& path);

// Each text written to PATH.tmp, then each renamed over its PATH in the
// order given, so that an interruption leaves the old or the new file, never
// half of one. Throws as open_or_throw() and write_or_throw() do.
void replace_files(const std::vector<std::pair<std::string, std::string_view>>& files);

}  // namespace ffteleop::row_files
