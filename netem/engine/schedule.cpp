#include "netem/engine/schedule.hpp"

#include <cmath>

#include "netem/engine/spec_error.hpp"
#include "netem/engine/spec_parser.hpp"
#include "netem/engine/spec_words.hpp"

namespace ffteleop::netem {
namespace {

const std::string kStepTime = "expected a step time like 10s (units s, ms, us, ns)";

}  // namespace

Schedule parse_schedule(std::string_view text) {
  const bool multiline = end_of(text).line > 1;
  Schedule schedule;
  std::size_t step_number = 0;
  for (const StepWords& step : split_steps(text)) {
    SpecContext context;
    context.lead = "netem schedule: step " + std::to_string(++step_number) + ",";
    context.show_line = multiline;
    context.end = step.end;
    context.end_name = "end of step";
    const Word& time_word = step.words.front();
    // A unit is required (a bare 0 aside): "10" could mean 10 s as well as tc's 10 us.
    auto at = parse_time_ns(time_word.text, std::nullopt);
    if (!at) {
      const auto bare = parse_time_ns(time_word.text, 1.0);
      if (!bare || *bare != 0.0) throw SpecError(context, 1, &time_word, kStepTime);
      at = 0.0;
    }
    if (*at < 0.0) {
      throw SpecError(context, 1, &time_word, "expected a step time, not a negative one");
    }
    if (*at > 1e15) throw SpecError(context, 1, &time_word, "expected a step time up to 1000000s");
    const std::int64_t at_ns = std::llround(*at);
    if (!schedule.steps.empty() && at_ns <= schedule.steps.back().at_ns) {
      throw SpecError(context, 1, &time_word,
                      "expected a time after " + format_time(schedule.steps.back().at_ns) +
                          ": steps must be in increasing time order");
    }
    context.first_word_number = 2;
    const std::vector<Word> spec_words(step.words.begin() + 1, step.words.end());
    schedule.steps.push_back(ScheduleStep{at_ns, parse_spec_words(spec_words, context)});
  }
  return schedule;
}

Schedule parse_impairment(std::string_view text) {
  const std::vector<StepWords> steps = split_steps(text);
  if (!steps.empty() && looks_numeric(steps.front().words.front().text)) {
    return parse_schedule(text);
  }
  return Schedule{{ScheduleStep{0, parse_spec(text)}}};
}

std::string to_string(const Schedule& schedule) {
  std::string out;
  for (const ScheduleStep& step : schedule.steps) {
    if (!out.empty()) out += "; ";
    out += format_time(step.at_ns);
    const std::string spec = to_string(step.spec);
    if (!spec.empty()) out += " " + spec;
  }
  return out;
}

}  // namespace ffteleop::netem
