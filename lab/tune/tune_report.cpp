#include "lab/tune/tune_report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/core/control/controller_registry.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "lab/analysis/metrics_json.hpp"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"
#include "lab/report/report.hpp"
#include "lab/sweep/progress.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

// Shortest text that reads back exactly ("nan", "inf" never appear in JSON: null).
std::string exact(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string short_number(double v) {
  if (std::isnan(v)) return "—";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

const char* stage_name(TuneStage s) {
  switch (s) {
    case TuneStage::kGlobal:
      return "global";
    case TuneStage::kLocal:
      return "local";
    case TuneStage::kSensitivity:
      return "sensitivity";
  }
  return "?";
}

bool has_roles(const TuneExperiment& t) {
  for (const char* role : {"A", "B", "C"}) {
    const ControllerEntry* e = controller_for_role(role);
    bool found = false;
    for (const std::string& c : t.spec.controllers) found = found || (e && c == e->name);
    if (!found) return false;
  }
  return true;
}

ControllerMetrics metrics_of(const TuneTrial& trial) {
  ControllerMetrics m;
  for (const tune::RunResult& r : trial.runs) m.put(r.controller, r.metrics);
  return m;
}

std::string convergence_csv(const TuneExperiment& t, const std::vector<TuneTrial>& trials) {
  std::ostringstream out;
  out << "evaluation,stage,lane,value,best_so_far,feasible";
  for (const tune::Objective& o : t.spec.objectives) out << "," << o.name;
  for (const tune::Param& p : t.spec.params) out << "," << p.path;
  out << "\n";
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const TuneTrial& trial : trials) {
    if (trial.score.feasible && !(trial.score.value >= best)) best = trial.score.value;
    out << trial.number << "," << stage_name(trial.stage) << "," << trial.lane << ","
        << exact(trial.score.value) << "," << (std::isnan(best) ? "" : exact(best)) << ","
        << (trial.score.feasible ? "true" : "false");
    for (const double f : trial.score.objectives) out << "," << (std::isfinite(f) ? exact(f) : "");
    for (const double v : trial.values) out << "," << exact(v);
    out << "\n";
  }
  return out.str();
}

}  // namespace

bool one_best_file(const TuneExperiment& t) {
  for (const tune::Param& p : t.spec.params) {
    for (const std::string& c : t.spec.controllers) {
      if (!p.applies_to(c)) return false;
    }
  }
  return true;
}

std::string best_scenario_text(const TuneExperiment& t, const std::string& controller,
                               const std::vector<double>& values) {
  const SweepPoint p = tune_point(t, controller, values);
  std::string text = "# ffteleop tune " + t.experiment.name + ": the best configuration" +
                     (one_best_file(t) ? "" : " of " + controller) + " (" +
                     describe_values(t.spec.params, values) + ")\n# ffteleop sim --controller " +
                     controller + " --config THIS_FILE";
  if (p.link) {
    text += " --netem-forward '" + p.link->forward.text + "' --netem-backward '" +
            p.link->backward.text + "'";
  }
  return text + "\n" + to_text(p.scenario);
}

TuneReport write_tune_report(const TuneReportInput& in) {
  const TuneExperiment& t = *in.tune;
  const tune::TuneSpec& spec = t.spec;
  const fs::path dir(in.dir);
  TuneReport report;
  const std::vector<TuneTrial>& trials = *in.trials;

  write_file(dir / "convergence.csv", convergence_csv(t, trials));
  report.files.push_back((dir / "convergence.csv").string());

  // The best scenario file(s).
  std::vector<std::string> best_files;
  if (in.best != nullptr) {
    if (one_best_file(t)) {
      write_file(dir / "best.pbtxt",
                 best_scenario_text(t, spec.controllers.front(), in.best->values));
      best_files.push_back("best.pbtxt");
    } else {
      for (const std::string& c : spec.controllers) {
        const std::string name = "best-" + c + ".pbtxt";
        write_file(dir / name, best_scenario_text(t, c, in.best->values));
        best_files.push_back(name);
      }
    }
  }
  for (const std::string& f : best_files) report.files.push_back((dir / f).string());

  // The Pareto front of the feasible evaluations over the two objectives.
  std::vector<std::size_t> front;
  if (spec.objectives.size() == 2) {
    std::vector<std::vector<double>> points;
    for (const TuneTrial& trial : trials) {
      points.push_back(trial.score.feasible
                           ? trial.score.objectives
                           : std::vector<double>{std::numeric_limits<double>::quiet_NaN(),
                                                 std::numeric_limits<double>::quiet_NaN()});
    }
    front = tune::pareto_front(points);
    std::ostringstream csv;
    csv << "evaluation," << spec.objectives[0].name << "," << spec.objectives[1].name;
    for (const tune::Param& p : spec.params) csv << "," << p.path;
    csv << "\n";
    for (const std::size_t i : front) {
      csv << trials[i].number << "," << exact(trials[i].score.objectives[0]) << ","
          << exact(trials[i].score.objectives[1]);
      for (const double v : trials[i].values) csv << "," << exact(v);
      csv << "\n";
    }
    write_file(dir / "pareto.csv", csv.str());
    report.files.push_back((dir / "pareto.csv").string());
  }

  // tune.json: nothing in it depends on time or the output folder.
  {
    std::ostringstream j;
    j << "{\n  \"name\": " << json_string(t.experiment.name)
      << ",\n  \"version\": " << json_string(kVersion) << ",\n  \"seed\": " << spec.search.seed
      << ",\n  \"evaluations\": " << trials.size() << ",\n  \"runs\": " << in.runs
      << ",\n  \"reused\": " << in.reused << ",\n  \"repeats\": " << in.cached
      << ",\n  \"feasible\": " << (in.best ? "true" : "false");
    const auto point = [&](const TuneTrial& trial) {
      std::ostringstream p;
      p << "{\"evaluation\": " << trial.number << ", \"value\": " << exact(trial.score.value)
        << ", \"objectives\": {";
      for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
        p << (i ? ", " : "") << json_string(spec.objectives[i].name) << ": "
          << exact(trial.score.objectives[i]);
      }
      p << "}, \"params\": {";
      for (std::size_t i = 0; i < spec.params.size(); ++i) {
        p << (i ? ", " : "") << json_string(spec.params[i].path) << ": " << exact(trial.values[i]);
      }
      p << "}}";
      return p.str();
    };
    if (!trials.empty()) j << ",\n  \"base\": " << point(trials.front());
    j << ",\n  \"best\": " << (in.best ? point(*in.best) : "null");
    j << ",\n  \"best_files\": [";
    for (std::size_t i = 0; i < best_files.size(); ++i) {
      j << (i ? ", " : "") << json_string(best_files[i]);
    }
    j << "]";
    if (!front.empty()) {
      j << ",\n  \"pareto\": [";
      for (std::size_t k = 0; k < front.size(); ++k) {
        j << (k ? ",\n    " : "\n    ") << point(trials[front[k]]);
      }
      j << "\n  ]";
    }
    j << "\n}\n";
    write_file(dir / "tune.json", j.str());
    report.files.push_back((dir / "tune.json").string());
  }

  // The figure.
  std::vector<std::string> figures;
  if (in.plot) {
    const std::vector<std::string> argv = {python_interpreter(),
                                           lab_script_path("plot_tune.py"),
                                           "--convergence",
                                           (dir / "convergence.csv").string(),
                                           "--out",
                                           (dir / "figures").string(),
                                           "--title",
                                           t.experiment.name};
    const ProcessResult plotted = run_process(argv);
    if (plotted.exit_status != 0) {
      throw std::runtime_error("plot_tune.py failed (exit " + std::to_string(plotted.exit_status) +
                               "); its message is above");
    }
    std::istringstream lines(plotted.stdout_text);
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty()) figures.push_back(line);
    }
  }
  for (const std::string& f : figures) report.files.push_back(f);

  // report.md
  std::ostringstream md;
  md << "# Tune: " << t.experiment.name << "\n\n"
     << "```sh\n"
     << in.command_line << "\n```\n\n"
     << "ffteleop " << kVersion << ", experiment `" << t.experiment.path << "` (preset `"
     << t.experiment.preset << "`, controllers";
  for (const std::string& c : spec.controllers) md << " `" << c << "`";
  md << "). Offline, deterministic; the objective, penalties and search are defined in "
        "docs/tuning.md.\n\n## The search\n\n"
     << "| parameter | from | to | scale | integer | controllers | base value |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const tune::Param& p : spec.params) {
    std::string controllers;
    for (const std::string& c : p.controllers) controllers += (controllers.empty() ? "" : ", ") + c;
    md << "| `" << p.path << "` | " << short_number(p.from) << " | " << short_number(p.to) << " | "
       << (p.scale == tune::Scale::kLog ? "log" : "linear") << " | " << (p.integer ? "yes" : "no")
       << " | " << (controllers.empty() ? "all" : controllers) << " | " << short_number(p.base)
       << (p.base < p.from || p.base > p.to
               ? " (outside: evaluation 0 at " + short_number(std::clamp(p.base, p.from, p.to)) +
                     ")"
               : "")
       << " |\n";
  }
  md << "\nObjectives (lower is better):\n\n";
  for (const tune::Objective& o : spec.objectives) {
    md << "- `" << o.name << "` (weight " << short_number(o.weight) << " in the search value) =";
    bool first = true;
    if (o.claims_distance) {
      md << " claims distance";
      first = false;
    }
    for (const tune::Term& term : o.terms) {
      md << (first ? " " : " + ") << short_number(term.weight) << " × " << (term.target ? "(" : "")
         << "`" << term.metric << "`"
         << (term.target ? " − " + short_number(*term.target) + ")²" : "") << " of "
         << (term.controller ? "`" + *term.controller + "`" : "the mean over the controllers");
      first = false;
    }
    md << "\n";
  }
  md << "\nConstraints: no run diverges (|ẋ| ≤ " << short_number(t.experiment.divergence_speed_mps)
     << " m/s, finite)";
  for (const tune::Constraint& c : spec.constraints) {
    md << "; `" << c.metric << "`" << (c.min ? " ≥ " + short_number(*c.min) : "")
       << (c.max ? " ≤ " + short_number(*c.max) : "") << " for "
       << (c.controller ? "`" + *c.controller + "`" : "every controller");
  }
  const tune::SearchSettings& s = spec.search;
  md << ".\n\nSearch: global `" << s.global << "` (" << s.global_evaluations
     << " evaluations, the base point first"
     << (s.global_lanes > 1 ? ", shared by " + std::to_string(s.global_lanes) + " lanes" : "")
     << "), then local `" << s.local << "` from the " << s.starts << " best distinct points ("
     << s.local_evaluations << " evaluations each), tolerance " << short_number(s.tolerance)
     << " in [0, 1] coordinates, seed " << s.seed;
  if (s.max_evaluations) md << ", at most " << *s.max_evaluations << " evaluations in all";
  md << ".\n\n"
     << trials.size() << " evaluations: " << in.runs << " runs simulated now, " << in.reused
     << " reused from the stored rows, " << in.cached << " repeats answered from this run's cache; "
     << format_duration(in.elapsed_s) << " of wall time in this run.\n\n";
  if (in.summary != nullptr) {
    md << "| stage | algorithm | start | best value | evaluations | NLopt stop |\n"
       << "|---|---|---|---|---|---|\n";
    const auto row = [&](const char* stage, const tune::LaneSummary& l) {
      md << "| " << stage << " | `" << l.algorithm << "` | "
         << describe_values(spec.params, tune::to_values(spec.params, l.start)) << " | "
         << short_number(l.best_value) << " | " << l.evaluations << " | " << l.result << " |\n";
    };
    for (const tune::LaneSummary& l : in.summary->global) row("global", l);
    for (const tune::LaneSummary& l : in.summary->local) row("local", l);
    md << "\n";
  }

  md << "## The best\n\n";
  if (in.best == nullptr) {
    md << "**No feasible point**: every evaluation diverged or broke a constraint; no best "
          "configuration is written.\n\n";
  } else {
    const TuneTrial& b = *in.best;
    md << "Evaluation " << b.number << " (" << stage_name(b.stage) << "), search value "
       << short_number(b.score.value);
    for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
      md << ", `" << spec.objectives[i].name << "` = " << short_number(b.score.objectives[i]);
    }
    if (!trials.empty()) md << " (base: " << short_number(trials.front().score.value) << ")";
    md << ".\n\n| parameter | base | best |\n|---|---|---|\n";
    for (std::size_t i = 0; i < spec.params.size(); ++i) {
      md << "| `" << spec.params[i].path << "` | " << short_number(spec.params[i].base) << " | "
         << format_axis_value(b.values[i]) << " |\n";
    }
    md << "\nScenario file" << (best_files.size() > 1 ? "s" : "") << ":";
    for (const std::string& f : best_files) md << " [`" << f << "`](" << f << ")";
    md << (best_files.size() > 1
               ? " — one per controller, since some parameters apply only to some controllers "
                 "(the others keep the base values)"
               : "")
       << "; run with `ffteleop sim --controller NAME --config FILE`.\n\n";
    std::vector<LabeledMetrics> rows;
    for (std::size_t i = 0; i < b.runs.size(); ++i) {
      rows.push_back({b.runs[i].controller, i < b.keys.size() ? b.keys[i] : "", b.runs[i].metrics});
    }
    md << "### Metrics at the best\n\n" << metrics_rows_markdown(rows) << "\n";
    if (has_roles(t) && !trials.empty()) {
      ConfigurationResult base_config, best_config;
      base_config.label = "base";
      base_config.metrics = metrics_of(trials.front());
      best_config.label = "best";
      best_config.metrics = metrics_of(b);
      best_config.changes = {"tuned"};
      base_config.changes = {"base"};
      md << "### Claims\n\n" << claim_table_markdown({base_config, best_config}) << "\n";
      const std::vector<tune::ClaimDistance> distances = tune::claim_distances(best_config.metrics);
      md << "Claims distance at the best: "
         << short_number(tune::claims_distance(best_config.metrics)) << " (per claim:";
      for (std::size_t i = 0; i < distances.size(); ++i) {
        md << (i ? "," : "") << " " << short_number(distances[i].distance)
           << (distances[i].missing ? " (n/a)" : "");
      }
      md << ").\n\n";
    }
    if (in.sensitivity != nullptr && !in.sensitivity->empty()) {
      const std::vector<tune::SensitivityPoint> points =
          tune::sensitivity_points(spec.params, b.values);
      md << "### Sensitivity\n\nThe search value with one parameter at 0.9 and 1.1 times its best "
            "value, the others at theirs (clamped to the bounds where marked; integers "
            "rounded).\n\n"
         << "| parameter | factor | value | search value | change | feasible |\n"
         << "|---|---|---|---|---|---|\n";
      bool better = false;
      for (std::size_t i = 0; i < points.size() && i < in.sensitivity->size(); ++i) {
        const TuneTrial& trial = (*in.sensitivity)[i];
        const double delta = trial.score.value - b.score.value;
        better = better || (trial.score.feasible && delta < 0);
        md << "| `" << spec.params[points[i].param].path << "` | ×"
           << short_number(points[i].factor) << " | " << format_axis_value(points[i].value)
           << (points[i].clamped ? " (clamped)" : "") << " | " << short_number(trial.score.value)
           << " | " << (delta >= 0 ? "+" : "") << short_number(delta) << " | "
           << (trial.score.feasible ? "yes" : "no: " + trial.score.why) << " |\n";
      }
      if (better) {
        md << "\nA neighbour is better than the best: the search stopped short of a local "
              "minimum there (more evaluations, or a smaller tolerance, would go on).\n";
      }
      md << "\n";
    }
  }
  if (spec.objectives.size() == 2) {
    md << "## Pareto front\n\nThe feasible evaluations no other beats on both `"
       << spec.objectives[0].name << "` and `" << spec.objectives[1].name << "` (" << front.size()
       << " of " << trials.size() << "; [`pareto.csv`](pareto.csv)).\n\n| evaluation | "
       << spec.objectives[0].name << " | " << spec.objectives[1].name << " | parameters |\n"
       << "|---|---|---|---|\n";
    for (const std::size_t i : front) {
      md << "| " << trials[i].number << " | " << short_number(trials[i].score.objectives[0])
         << " | " << short_number(trials[i].score.objectives[1]) << " | "
         << describe_values(spec.params, trials[i].values) << " |\n";
    }
    md << "\n";
  }
  md << "## Convergence\n\nThe best feasible search value so far against the evaluation "
        "([`convergence.csv`](convergence.csv)).\n\n";
  for (const std::string& f : figures) {
    md << "![convergence](" << fs::relative(f, dir).string() << ")\n";
  }
  if (figures.empty()) md << "(no figure: --no-plot)\n";
  md << "\nThe runs: [`results.csv`](results.csv), [`results.jsonl`](results.jsonl) (the sweep's "
        "row format).\n";
  write_file(dir / "report.md", md.str());
  report.path = (dir / "report.md").string();
  // report.html beside it, like the other reports; with the figure only, so
  // that --no-plot needs no Python at all.
  if (in.plot) report.files.push_back(write_html_report(report.path));
  return report;
}

}  // namespace ffteleop
