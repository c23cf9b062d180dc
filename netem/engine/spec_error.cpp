#include "netem/engine/spec_error.hpp"

namespace ffteleop::netem {
namespace {

std::string where(const SpecContext& context, std::size_t line, std::size_t column) {
  std::string out = context.show_line ? "line " + std::to_string(line) + ", " : "";
  return out + "column " + std::to_string(column);
}

std::string message(const SpecContext& context, std::size_t word_number, const Word* word,
                    const std::string& problem) {
  std::string out = context.lead + " word " + std::to_string(word_number) + " ";
  if (word != nullptr) {
    out += "'" + std::string(word->text) + "' (" + where(context, word->line, word->column) + ")";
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
