#include "netem/engine/spec_error.hpp"

namespace ffteleop::netem {
namespace {

std::string where(const SpecContext& context, std::size_t line, std::size_t column) {
  std::string out = context.show_line ? "line " + std::to_string(line) + ", " : "";
  return out + "column " + std::to_string(column);
}

// The word as the message shows it: non-printable bytes escaped, and cut, so
// that a megabyte of garbage gives a line a person can read.
std::string shown(std::string_view word) {
  constexpr std::size_t kMaxShown = 40;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < word.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(word[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += std::string("\\x") + kHex[c >> 4] + kHex[c & 15];
    }
  }
  if (word.size() > kMaxShown) out += "... (" + std::to_string(word.size()) + " bytes)";
  return out;
}

std::string message(const SpecContext& context, std::size_t word_number, const Word* word,
                    const std::string& problem) {
  std::string out = context.lead + " word " + std::to_string(word_number) + " ";
  if (word != nullptr) {
    out += "'" + shown(word->text) + "' (" + where(context, word->line, word->column) + ")";
  } else {
    out +=
        "(" + context.end_name + ", " + where(context, context.end.line, context.end.column) + ")";
  }
  return out + ": " + problem;
}

}  // namespace

SpecError::SpecError(const SpecContext& context, std::size_t word_number, const Word* word,
                     const std::string& problem)
    : std::invalid_argument(message(context, word_number, word, problem)),
      word_number_(word_number),
      word_(word != nullptr ? std::string(word->text) : std::string()),
      line_(word != nullptr ? word->line : context.end.line),
      column_(word != nullptr ? word->column : context.end.column),
      problem_(problem) {}

}  // namespace ffteleop::netem
