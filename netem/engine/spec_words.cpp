#include "netem/engine/spec_words.hpp"

#include <cctype>

namespace ffteleop::netem {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Walks `text` keeping line and column, cutting words at blanks and, when
// `steps` is true, steps at ';' and '\n' with '#' comments removed.
class Splitter {
 public:
  explicit Splitter(std::string_view text) : text_(text) {}

  std::vector<StepWords> run(bool steps) {
    std::vector<StepWords> out(1);
    bool in_comment = false;
    for (std::size_t i = 0; i < text_.size(); ++i) {
      const char c = text_[i];
      if (c == '\n') {
        close_word(out.back(), i);
        in_comment = false;
        if (steps) close_step(out, i);
        ++line_;
        line_start_ = i + 1;
        continue;
      }
      if (in_comment) continue;
      if (steps && (c == ';' || c == '#')) {
        close_word(out.back(), i);
        if (c == '#') {
          in_comment = true;
        } else {
          close_step(out, i);
        }
        continue;
      }
      if (is_blank(c)) {
        close_word(out.back(), i);
      } else if (!word_start_set_) {
        word_start_ = i;
        word_start_set_ = true;
      }
    }
    close_word(out.back(), text_.size());
    close_step(out, text_.size());
    out.pop_back();  // the last step has no words: the one close_step opened, or an empty one
    return out;
  }

 private:
  void close_word(StepWords& step, std::size_t end) {
    if (!word_start_set_) return;
    step.words.push_back(
        Word{text_.substr(word_start_, end - word_start_), line_, word_start_ - line_start_ + 1});
    word_start_set_ = false;
    word_start_ = 0;
  }

  void close_step(std::vector<StepWords>& steps, std::size_t end) {
    StepWords& step = steps.back();
    step.end = TextEnd{line_, end - line_start_ + 1};
    if (!step.words.empty()) steps.emplace_back();
  }

  std::string_view text_;
  std::size_t line_ = 1;
  std::size_t line_start_ = 0;
  std::size_t word_start_ = 0;
  bool word_start_set_ = false;
};

}  // namespace

std::vector<Word> split_words(std::string_view text) {
  std::vector<StepWords> steps = Splitter(text).run(false);
  return steps.empty() ? std::vector<Word>{} : std::move(steps.front().words);
}

std::vector<StepWords> split_steps(std::string_view text) { return Splitter(text).run(true); }

TextEnd end_of(std::string_view text) {
  TextEnd end;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++end.line;
      line_start = i + 1;
    }
  }
  end.column = text.size() - line_start + 1;
  return end;
}

bool looks_numeric(std::string_view word) {
  if (word.empty()) return false;
  std::size_t i = word[0] == '-' ? 1 : 0;
  if (i < word.size() && word[i] == '.') ++i;
  return i < word.size() && is_digit(word[i]);
}

}  // namespace ffteleop::netem
