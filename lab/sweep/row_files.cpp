#include "lab/sweep/row_files.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace ffteleop::row_files {

namespace {

std::optional<std::size_t> parse_index(std::string_view text) {
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace

// Columns outside quotes, for telling a complete CSV row from a cut one.
std::size_t csv_columns(const std::string& line) {
  std::size_t columns = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) ++columns;
  }
  return quoted ? 0 : columns;
}

// Complete lines only: a last line without its newline was cut by a crash.
std::vector<std::string> complete_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  if (!in) return lines;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    lines.push_back(text.substr(begin, end - begin));
  }
  return lines;
}

// "N,key,digest,..." (keys and digests hold no ',' or '"').
std::optional<ParsedRow> parse_csv_row(const std::string& line) {
  const std::size_t a = line.find(',');
  if (a == std::string::npos) return std::nullopt;
  const std::size_t b = line.find(',', a + 1);
  if (b == std::string::npos) return std::nullopt;
  const std::size_t c = line.find(',', b + 1);
  if (c == std::string::npos) return std::nullopt;
  ParsedRow row;
  const auto index = parse_index(std::string_view(line).substr(0, a));
  if (!index) return std::nullopt;
  row.index = *index;
  row.key = line.substr(a + 1, b - a - 1);
  row.digest = line.substr(b + 1, c - b - 1);
  row.rest = line.substr(a + 1);
  return row;
}

// {"index": N, "key": "K", "digest": "D", ...}
std::optional<ParsedRow> parse_json_row(const std::string& line) {
  constexpr std::string_view kIndex = "{\"index\": ";
  constexpr std::string_view kKey = "\"key\": \"";
  constexpr std::string_view kDigest = "\", \"digest\": \"";
  if (!line.starts_with(kIndex) || !line.ends_with("}")) return std::nullopt;
  const std::size_t comma = line.find(", ", kIndex.size());
  if (comma == std::string::npos) return std::nullopt;
  ParsedRow row;
  const auto index =
      parse_index(std::string_view(line).substr(kIndex.size(), comma - kIndex.size()));
  if (!index) return std::nullopt;
  row.index = *index;
  row.rest = line.substr(comma + 2);
  if (!row.rest.starts_with(kKey)) return std::nullopt;
  const std::size_t key_end = row.rest.find('"', kKey.size());
  if (key_end == std::string::npos) return std::nullopt;
  row.key = row.rest.substr(kKey.size(), key_end - kKey.size());
  if (row.rest.compare(key_end, kDigest.size(), kDigest) != 0) return std::nullopt;
  const std::size_t digest_begin = key_end + kDigest.size();
  const std::size_t digest_end = row.rest.find('"', digest_begin);
  if (digest_end == std::string::npos) return std::nullopt;
  row.digest = row.rest.substr(digest_begin, digest_end - digest_begin);
  return row;
}

std::FILE* open_or_throw(const std::string& path, const char* mode) {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (f == nullptr) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  return f;
}

void write_or_throw(std::FILE* f, std::string_view text, const std::string& path) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0) {
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  }
}

void replace_files(const std::vector<std::pair<std::string, std::string_view>>& files) {
  for (const auto& [path, text] : files) {
    const std::string tmp = path + ".tmp";
    std::FILE* f = open_or_throw(tmp, "wb");
    try {
      write_or_throw(f, text, tmp);
    } catch (...) {
      std::fclose(f);
      throw;
    }
    std::fclose(f);
  }
  for (const auto& [path, text] : files) std::filesystem::rename(path + ".tmp", path);
}

}  // namespace ffteleop::row_files
