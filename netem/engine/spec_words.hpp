// Words of an impairment spec or schedule, with where they stand in the text,
// so that every error can name the word, its position and its column.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

namespace ffteleop::netem {

struct Word {
  std::string_view text;   // a view into the text that was split
  std::size_t line = 1;    // 1-based
  std::size_t column = 1;  // 1-based, in bytes from the start of its line
};

// Where the words of one spec end: what an error says when a required word is missing.
struct TextEnd {
  std::size_t line = 1;
  std::size_t column = 1;  // one past the last character
};

// Splits on spaces and tabs (and newlines, which only count for `line`).
std::vector<Word> split_words(std::string_view text);

// One step of a schedule: its words (the first is its time) and where it ends.
struct StepWords {
  std::vector<Word> words;
  TextEnd end;
};

// Splits a schedule into steps at ';' and newlines, dropping '#' comments
// (to the end of the line) and empty steps.
std::vector<StepWords> split_steps(std::string_view text);

// The end of `text` as a position, for errors about a missing last word.
TextEnd end_of(std::string_view text);

// True if the word starts like a number ("5", "0.5", ".5", "-5"): such a word
// is taken as an optional argument (tc's NEXT_IS_NUMBER, widened to signs and
// dots so that "-5ms" is reported as negative rather than as an unknown word).
bool looks_numeric(std::string_view word);

}  // namespace ffteleop::netem
