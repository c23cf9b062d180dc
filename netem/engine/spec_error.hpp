// The one exception a malformed spec or schedule raises. Its message names the
// offending word, its 1-based position among the words and its column:
//   netem spec: word 3 'foo' (column 11): expected a keyword (delay, loss, ...)
//   netem spec: word 2 (end of spec, column 6): expected a time like 100ms after 'delay'
//   netem schedule: step 2, word 1 '5s' (column 18): expected a time after 10s ...
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include "netem/engine/spec_words.hpp"

namespace ffteleop::netem {

// Where the words being parsed come from, for the messages.
struct SpecContext {
  std::string lead = "netem spec:";   // "netem schedule: step 2," in a schedule
  std::size_t first_word_number = 1;  // the number words[0] has in messages
  bool show_line = false;             // the text has several lines: say which
  TextEnd end;                        // where the words end
  std::string end_name = "end of spec";
};

class SpecError : public std::invalid_argument {
 public:
  // `word` is null when the problem is a missing word at the end.
  SpecError(const SpecContext& context, std::size_t word_number, const Word* word,
            const std::string& problem);

  std::size_t word_number() const { return word_number_; }
  const std::string& word() const { return word_; }  // empty at the end of the text
  std::size_t line() const { return line_; }
  std::size_t column() const { return column_; }
  const std::string& problem() const { return problem_; }

 private:
  std::size_t word_number_;
  std::string word_;
  std::size_t line_;
  std::size_t column_;
  std::string problem_;
};

}  // namespace ffteleop::netem
