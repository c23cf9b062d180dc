// Experiment files (lab/sweep/experiment): parsing, checks with located messages,
// point expansion; the sweep results store (lab/sweep/sweep_results): rows,
// resume, cut lines; progress formatting (lab/sweep/progress).
#include "lab/sweep/experiment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/edge/config/scenario_io.hpp"
#include "lab/live/link_impairments.hpp"
#include "lab/sweep/progress.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

class ExperimentFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffteleop-experiment-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "exp.pbtxt") {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // The message load_experiment throws for `text`, "" if none.
  std::string error_of(const std::string& text) {
    const std::string path = write(text);
    try {
      load_experiment(path);
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path, 0), 0U) << "no file name first: " << message;
      return message.substr(path.size());
    }
    return "";
  }

  fs::path dir_;
};

constexpr const char* kDelaySweep = R"(
name: "small"
controllers: "direct"
controllers: "tuning"
scenario { simulation { duration_s: 5 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  range { from: 0 to: 0.3 step: 0.1 }
}
)";

TEST_F(ExperimentFile, ExpandsEveryCombinationWithEveryController) {
  const Experiment e = load_experiment(write(kDelaySweep));
  EXPECT_EQ(e.name, "small");
  EXPECT_DOUBLE_EQ(e.scenario.simulation.duration_s, 5.0);
  ASSERT_EQ(e.axes.size(), 1U);
  EXPECT_EQ(e.axes[0].values, (std::vector<double>{0.0, 0.1, 0.2, 0.3}))
      << "from + i*step (not a running sum), the last one clamped to `to`";
  const std::vector<SweepPoint> points = expand_points(e);
  ASSERT_EQ(points.size(), 8U);
  EXPECT_EQ(points[0].key, "direct|round_trip_delay_s=0");
  EXPECT_EQ(points[1].key, "tuning|round_trip_delay_s=0");
  EXPECT_EQ(points[3].key, "tuning|round_trip_delay_s=0.1");
  EXPECT_DOUBLE_EQ(points[3].scenario.link.forward_delay_s, 0.05);
  EXPECT_DOUBLE_EQ(points[3].scenario.link.backward_delay_s, 0.05);
  EXPECT_FALSE(points[3].link.has_value()) << "no spec: the scenario's constant delays";
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i].index, i);
}

TEST_F(ExperimentFile, DigestIsStableAndFollowsWhatTheRunDepends) {
  const auto a = expand_points(load_experiment(write(kDelaySweep)));
  const auto b = expand_points(load_experiment(write(kDelaySweep)));
  std::string changed = kDelaySweep;
  changed.replace(changed.find("duration_s: 5"), 13, "duration_s: 6");
  const auto c = expand_points(load_experiment(write(changed)));
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].digest, b[i].digest);
    EXPECT_NE(a[i].digest, c[i].digest) << "the scenario changed";
    EXPECT_EQ(a[i].digest.size(), 16U);
  }
  EXPECT_NE(a[0].digest, a[2].digest);
}

TEST_F(ExperimentFile, IdealizedPointsHaveTheirOwnDigests) {
  const Experiment plain = load_experiment(write(kDelaySweep));
  Experiment idealized = load_experiment(write(kDelaySweep));
  mark_idealized(idealized);
  Experiment again = load_experiment(write(kDelaySweep));
  mark_idealized(again);
  ASSERT_EQ(plain.points.size(), idealized.points.size());
  for (std::size_t i = 0; i < plain.points.size(); ++i) {
    EXPECT_NE(plain.points[i].digest, idealized.points[i].digest)
        << "a store must not resume idealized rows as default ones";
    EXPECT_EQ(idealized.points[i].digest, again.points[i].digest);
    EXPECT_EQ(idealized.points[i].digest.size(), 16U);
    EXPECT_EQ(plain.points[i].key, idealized.points[i].key);
  }
}

TEST_F(ExperimentFile, PlaceholdersTakeTheAxisValuesIntoTheSpecs) {
  const Experiment e = load_experiment(write(R"(
controllers: "tuning"
forward: "delay 100ms {jitter_ms}ms distribution normal"
axis { name: "jitter_ms" values: [1, 2.5] }
axis { name: "loss_pct" values: [0, 5] }
backward: "delay 100ms loss random {loss_pct}%"
)"));
  EXPECT_EQ(e.name, "exp") << "the file's stem when no name is given";
  const auto points = expand_points(e);
  ASSERT_EQ(points.size(), 4U);
  ASSERT_TRUE(points[3].link.has_value());
  EXPECT_EQ(points[1].key, "tuning|jitter_ms=1|loss_pct=5") << "the last axis varies fastest";
  EXPECT_EQ(points[3].link->forward.text, "delay 100ms 2.5ms distribution normal");
  EXPECT_EQ(points[3].link->backward.text, "delay 100ms loss random 5%");
}

TEST_F(ExperimentFile, OneSpecGivenTheOtherDirectionKeepsTheScenarioDelay) {
  const auto points = expand_points(load_experiment(write(R"(
controllers: "direct"
forward: "delay 50ms"
)")));
  ASSERT_EQ(points.size(), 1U);
  ASSERT_TRUE(points[0].link.has_value());
  EXPECT_EQ(points[0].link->backward.text, "delay 100ms");
}

// A scenario delay's spec holds every sample in flight within netem's limit,
// so the live link delivers what the offline delay line does.
TEST(ConstantDelaySpec, RaisesTheQueueLimitForLongDelays) {
  EXPECT_EQ(constant_delay_spec(0.1, 0.001), "delay 100ms");
  EXPECT_EQ(constant_delay_spec(0.5, 0.001), "delay 500ms");
  EXPECT_EQ(constant_delay_spec(2.0, 0.001), "delay 2s limit 2516");
}

TEST(FormatAxisValue, ShortestDecimalThatReadsBack) {
  EXPECT_EQ(format_axis_value(0.2), "0.2");
  EXPECT_EQ(format_axis_value(1e6), "1000000");
  EXPECT_EQ(format_axis_value(-3.5), "-3.5");
  EXPECT_EQ(format_axis_value(-0.0), "0");
  EXPECT_EQ(format_axis_value(0.1 + 0.2), "0.30000000000000004");
}

// The names come from the controller registry, and so does the message.
TEST_F(ExperimentFile, AnUnknownControllerIsAnErrorListingTheRegisteredOnes) {
  const std::string message = error_of("controllers: \"tunning\"");
  EXPECT_EQ(message, ":1:1: controllers = \"tunning\": " +
                         controller_registry().unknown_name_message("tunning"));
  for (const std::string& name : controller_registry().names()) {
    EXPECT_NE(message.find(name), std::string::npos) << name;
  }
}

// Each registered controller names its section of the scenario; the section
// must exist there (so `--set <section>.<field>` and sweep axes reach it).
TEST(ControllerSections, EveryRegisteredControllersParameterSectionIsInTheScenario) {
  const std::string text = to_text(Scenario{});
  for (const ControllerEntry& e : controller_registry().entries()) {
    EXPECT_NE(text.find("\n" + std::string(e.parameter_section) + " {"), std::string::npos)
        << e.name << ": no section '" << e.parameter_section << "' in\n"
        << text;
  }
}

struct BadFile {
  const char* text;
  const char* message;  // after "<path>"
};

class ExperimentErrors : public ExperimentFile, public ::testing::WithParamInterface<BadFile> {};

TEST_P(ExperimentErrors, NameTheLineColumnFieldAndValue) {
  EXPECT_EQ(error_of(GetParam().text), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Table, ExperimentErrors,
    ::testing::Values(
        BadFile{"axis { nam: \"x\" }",
                ":1:11: Message type \"ffteleop.config.Axis\" has no field named \"nam\". Did you "
                "mean \"name\"?"},
        BadFile{"controllers: \"direct\"\ncontrollers: \"direct\"",
                ":2:1: controllers = \"direct\": given twice"},
        BadFile{"name: \"a b\"",
                ":1:1: name = \"a b\": letters, digits, '-', '_' and '.' only, 1 to 64 of them"},
        BadFile{"preset: \"papr\"", ":1:1: papr: unknown preset (known: paper, paper-calibrated)"},
        BadFile{"scenario {\n  link { forward_delay_s: -1 }\n}",
                ":2:10: link.forward_delay_s = -1: must be in [0, 10]"},
        BadFile{"axis { name: \"Delay\" values: 1 set { field: \"link.forward_delay_s\" } }",
                ":1:8: axis name = \"Delay\": a lower-case letter, then lower-case letters, "
                "digits and '_' (at most 64)"},
        BadFile{"axis { name: \"diverged\" values: 1 }",
                ":1:8: axis name = \"diverged\": reserved for a result column"},
        BadFile{"axis { name: \"d\" values: 1 set { field: \"link.forward_delay\" } }",
                ":1:28: axis d set field = \"link.forward_delay\": no such scenario field"},
        BadFile{"axis { name: \"d\" values: 1 set { field: \"name\" } }",
                ":1:28: axis d set field = \"name\": not a number field"},
        BadFile{"axis { name: \"d\" values: 1 }",
                ":1:1: axis d changes nothing: give it `set` targets or use {d} in forward or "
                "backward"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" } }",
                ":1:1: axis d: no values and no range"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" } values: 1 "
                "range { from: 0 to: 1 step: 1 } }",
                ":1:1: axis d: give values, range or strings, only one of them"},
        BadFile{"axis { name: \"p\" set { field: \"passivity.method\" }\n"
                "  strings: [\"none\", \"tdpa2\"] }",
                ":1:1: axis p strings = \"tdpa2\": passivity.method = \"tdpa2\": unknown passivity "
                "method 'tdpa2' (registered: none, tdpa, wave)"},
        // One `strings:` per word: the message points at the word itself (a
        // [list] has one location for all its words: the axis's).
        BadFile{"axis { name: \"p\" set { field: \"passivity.method\" }\n"
                "  strings: \"none\"\n  strings: \"wav\" }",
                ":3:3: axis p strings = \"wav\": passivity.method = \"wav\": unknown passivity "
                "method 'wav' (registered: none, tdpa, wave)"},
        BadFile{"axis { name: \"p\" set { field: \"passivity.method\" } strings: [\"tdpa\", "
                "\"tdpa\"] }",
                ":1:1: axis p strings = \"tdpa\": given twice"},
        BadFile{"axis { name: \"p\" set { field: \"link.forward_delay_s\" } strings: \"tdpa\" }",
                ":1:18: axis p set field = \"link.forward_delay_s\": not a text field (an axis of "
                "strings sets text fields only)"},
        BadFile{
            "axis { name: \"p\" set { field: \"passivity.method\" scale: 2 } strings: \"tdpa\" }",
            ":1:18: axis p set scale: an axis of strings takes no scale"},
        BadFile{
            "axis { name: \"p\" set { field: \"passivity.method\" } values: 1 strings: \"tdpa\" }",
            ":1:1: axis p: give values, range or strings, only one of them"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" }\n"
                "  range { from: 1 to: 0 step: 1 } }",
                ":2:3: range to = 0: must be >= from (1)"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" }\n"
                "  range { from: 0 to: 1 step: 0 } }",
                ":2:3: range step = 0: must be > 0"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" }\n"
                "  range { from: 0 to: 1 step: 1e-6 } }",
                ":2:3: range gives 1000001 values: at most 10000"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" } range { from: 0 } }",
                ":1:56: range needs from, to and step"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" } values: [0, 20] }",
                ":1:1: sweep point at d=20: link.forward_delay_s = 20: must be in [0, 10]"},
        BadFile{"forward: \"delay {jitter}ms\"", ":1:1: {jitter}: no axis of that name"},
        BadFile{"forward: \"delay {x ms\"", ":1:1: '{' at column 7 is not closed"},
        BadFile{"axis { name: \"j\" values: [1] }\nforward: \"delay 100ms {j}ms distrib normal\"",
                ":2:1: forward 'delay 100ms 1ms distrib normal' at j=1: netem spec: word 4 "
                "'distrib' (column 17): expected a keyword (delay, distribution, loss, duplicate, "
                "reorder, gap, rate, slot, seed, trace, reorder-policy, limit)"},
        BadFile{"divergence_speed_mps: 0", ":1:1: divergence_speed_mps = 0: must be > 0"},
        BadFile{"axis { name: \"d\" set { field: \"link.forward_delay_s\" } values: 1 }\n"
                "axis { name: \"e\" set { field: \"link.forward_delay_s\" } values: 1 }",
                ":2:18: axis e set field = \"link.forward_delay_s\": already set by another axis "
                "or target"},
        BadFile{"name: 3", ":1:7: Expected string, got: 3"}));

constexpr const char* kPassivitySweep = R"(
name: "layers"
controllers: "direct"
controllers: "tuning"
scenario { simulation { duration_s: 5 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  values: [0.2, 0.6]
}
axis {
  name: "passivity"
  set { field: "passivity.method" }
  strings: ["none", "tdpa", "wave"]
}
)";

TEST_F(ExperimentFile, AnAxisOfStringsSetsATextFieldPerPoint) {
  const Experiment e = load_experiment(write(kPassivitySweep));
  ASSERT_EQ(e.axes.size(), 2U);
  EXPECT_TRUE(e.axes[1].is_text());
  EXPECT_EQ(e.axes[1].strings, (std::vector<std::string>{"none", "tdpa", "wave"}));
  ASSERT_EQ(e.points.size(), 12U) << "2 delays x 3 methods x 2 controllers";
  EXPECT_EQ(e.points[0].key, "direct|round_trip_delay_s=0.2|passivity=none");
  EXPECT_EQ(e.points[3].key, "tuning|round_trip_delay_s=0.2|passivity=tdpa");
  EXPECT_EQ(e.points[11].key, "tuning|round_trip_delay_s=0.6|passivity=wave");
  const char* methods[] = {"none", "none", "tdpa", "tdpa", "wave", "wave"};
  std::set<std::string> digests;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(e.points[i].scenario.passivity.method, methods[i]) << i;
    EXPECT_DOUBLE_EQ(e.points[i].scenario.link.forward_delay_s, 0.1);
    EXPECT_EQ(axis_value_text(e.axes[1], e.points[i].axis_values[1]), methods[i]);
  }
  for (const SweepPoint& p : e.points) digests.insert(p.digest);
  EXPECT_EQ(digests.size(), e.points.size()) << "every method has its own digest";
  // The words reach the specs' placeholders too.
  const Experiment spec = load_experiment(
      write("axis { name: \"m\" strings: [\"10\", \"20\"] }\nforward: \"delay {m}ms\"", "s.pbtxt"));
  ASSERT_TRUE(spec.points[0].link.has_value());
  EXPECT_EQ(spec.points.back().link->forward.text, "delay 20ms");
}

TEST_F(ExperimentFile, PassivityFromTheCommandLineAddsOrReplacesTheAxis) {
  // Added: the file has no passivity axis; it varies fastest.
  Experiment added = load_experiment(write(kDelaySweep));
  override_passivity_axis(added, {"tdpa", "wave"});
  ASSERT_EQ(added.axes.size(), 2U);
  EXPECT_EQ(added.axes[1].name, "passivity");
  ASSERT_EQ(added.points.size(), 16U) << "4 delays x 2 methods x 2 controllers";
  EXPECT_EQ(added.points[0].key, "direct|round_trip_delay_s=0|passivity=tdpa");
  EXPECT_EQ(added.points[2].scenario.passivity.method, "wave");
  EXPECT_NE(added.points[0].digest, added.points[2].digest);

  // Replaced: the file's axis keeps its name and place, with the new words.
  const std::string path = write(kPassivitySweep);
  Experiment replaced = load_experiment(path);
  override_passivity_axis(replaced, {"wave"});
  ASSERT_EQ(replaced.axes.size(), 2U);
  EXPECT_EQ(replaced.axes[1].strings, std::vector<std::string>{"wave"});
  ASSERT_EQ(replaced.points.size(), 4U);
  const Experiment from_file = load_experiment(path);
  EXPECT_EQ(replaced.points[0].key, from_file.points[4].key);
  EXPECT_EQ(replaced.points[0].digest, from_file.points[4].digest)
      << "the same point, the same digest, however its axis was given";

  // What the sweep keeps as OUT/experiment.pbtxt reads back as the same points.
  const Experiment copy =
      load_experiment(write(experiment_text_with_passivity(path, {"wave"}), "copy.pbtxt"));
  ASSERT_EQ(copy.points.size(), replaced.points.size());
  for (std::size_t i = 0; i < copy.points.size(); ++i) {
    EXPECT_EQ(copy.points[i].digest, replaced.points[i].digest) << i;
  }
  const Experiment copy_added = load_experiment(
      write(experiment_text_with_passivity(write(kDelaySweep, "d.pbtxt"), {"tdpa", "wave"}),
            "copy2.pbtxt"));
  ASSERT_EQ(copy_added.points.size(), added.points.size());
  EXPECT_EQ(copy_added.points[5].digest, added.points[5].digest);

  // Bad lists, named by the option.
  auto error = [&](const std::vector<std::string>& methods) {
    Experiment e = load_experiment(path);
    try {
      override_passivity_axis(e, methods);
    } catch (const ConfigError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  EXPECT_EQ(error({"none", "tdpaa"}),
            "--passivity: unknown passivity method 'tdpaa' (registered: none, tdpa, wave)");
  EXPECT_EQ(error({"tdpa", "tdpa"}), "--passivity: 'tdpa': given twice");
  EXPECT_EQ(error({}), "--passivity: no method given (registered: none, tdpa, wave)");
}

TEST_F(ExperimentFile, MissingEmptyAndHugeFiles) {
  EXPECT_THROW(load_experiment((dir_ / "none.pbtxt").string()), ConfigError);
  EXPECT_EQ(expand_points(load_experiment(write(""))).size(), 3U)
      << "an empty file is the paper experiment: one point per controller";
  EXPECT_NE(error_of(std::string(2 << 20, '#')).find("larger than 1 MiB"), std::string::npos);
}

TEST_F(ExperimentFile, RefusesMorePointsThanAllowed) {
  const std::string path = write(kDelaySweep);  // 4 delays x 2 controllers
  EXPECT_EQ(load_experiment(path, 8).axes.size(), 1U);
  try {
    load_experiment(path, 7);
    FAIL() << "8 points accepted with a limit of 7";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":6:1: the sweep would have more than 7 points");
  }
}

// --- results store ---------------------------------------------------------

class Store : public ExperimentFile {
 protected:
  void SetUp() override {
    ExperimentFile::SetUp();
    experiment_ = load_experiment(write(kDelaySweep));
    points_ = expand_points(experiment_);
  }

  static SweepOutcome outcome(double rise_s) {
    SweepOutcome o;
    o.metrics.rise_time_s = rise_s;
    return o;
  }

  void store_points(SweepStore& store, std::size_t count) {
    const SweepTable table(experiment_);
    for (std::size_t i = 0; i < count; ++i) {
      store.append(points_[i], table.csv_row(points_[i], outcome(1.0 + static_cast<double>(i))),
                   table.json_row(points_[i], outcome(1.0 + static_cast<double>(i))));
    }
  }

  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / "out" / name);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  std::size_t lines(const std::string& name) const {
    const std::string text = read(name);
    return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  }

  Experiment experiment_;
  std::vector<SweepPoint> points_;
};

TEST_F(Store, RowsCarryEveryMetricAndParameterInBothFiles) {
  const SweepTable table(experiment_);
  const std::string header = table.csv_header();
  EXPECT_EQ(header.rfind("index,key,digest,controller,round_trip_delay_s,diverged,rise_time_s,", 0),
            0U);
  EXPECT_NE(header.find(",backstepping.lambda,"), std::string::npos) << "scenario parameters";
  const std::string json = table.json_row(points_[3], outcome(2.5));
  EXPECT_EQ(json.rfind("\"key\": \"tuning|round_trip_delay_s=0.1\", \"digest\": \"", 0), 0U);
  EXPECT_NE(json.find("\"rise_time_s\": 2.5"), std::string::npos);
  EXPECT_NE(json.find("\"impact_force_n\": null"), std::string::npos);
  EXPECT_NE(json.find("\"link.forward_delay_s\": 0.05"), std::string::npos);
  // Every CSV column has its cell.
  const std::string row = table.csv_row(points_[3], outcome(2.5));
  EXPECT_EQ(std::count(header.begin(), header.end(), ','),
            std::count(row.begin(), row.end(), ',') + 1)
      << "the row lacks only the index";
}

TEST_F(Store, TransparencyColumnsComeAfterTheOlderOnes) {
  const SweepTable table(experiment_);
  const std::string header = table.csv_header();
  // The columns before them keep their places (older results.csv files and
  // scripts read them by position and by name).
  const std::string older =
      ",diverged,rise_time_s,puncture_overshoot_mps,impact_force_n,collision_settling_s,"
      "collision_settling_20_s,control_tv_n,max_abs_fc_dot_nps,peak_contact_force_n,"
      "max_abs_velocity_mps,max_velocity_after_puncture_mps,max_abs_fc_n,final_measured_force_n,"
      "puncture_time_s,contact_time_s,duration_s,finite,forward_delay_p50_ms,"
      "backward_delay_p50_ms,round_trip_p50_ms,safe_hold_s,force_error_rms_n,"
      "contact_force_error_rms_n,max_abs_position_drift_m,dissipated_energy_j,forward,backward,";
  EXPECT_NE(header.find(older), std::string::npos) << header.substr(0, 600);
  SweepOutcome o = outcome(2.0);
  o.metrics.force_error_rms_n = 0.0012;
  o.metrics.max_abs_position_drift_m = 0.004;
  o.metrics.dissipated_energy_j = 2.5e-6;
  const std::string json = table.json_row(points_[0], o);
  EXPECT_NE(json.find("\"force_error_rms_n\": 0.0012"), std::string::npos) << json;
  EXPECT_NE(json.find("\"contact_force_error_rms_n\": null"), std::string::npos);
  EXPECT_NE(json.find("\"max_abs_position_drift_m\": 0.004"), std::string::npos);
  EXPECT_NE(json.find("\"dissipated_energy_j\": 2.5e-06"), std::string::npos);
  for (const char* name : {"force_error_rms_n", "contact_force_error_rms_n",
                           "max_abs_position_drift_m", "dissipated_energy_j"}) {
    EXPECT_NE(std::find(sweep_metric_names().begin(), sweep_metric_names().end(), name),
              sweep_metric_names().end())
        << name;
  }
}

TEST_F(Store, AnAxisOfStringsIsATextColumnAndResumes) {
  const Experiment e = load_experiment(write(kPassivitySweep, "p.pbtxt"));
  const SweepTable table(e);
  const std::string header = table.csv_header();
  EXPECT_EQ(header.rfind("index,key,digest,controller,round_trip_delay_s,passivity,diverged,", 0),
            0U);
  const std::string row = table.csv_row(e.points[2], outcome(1.0));
  EXPECT_EQ(row.rfind(e.points[2].key + "," + e.points[2].digest + ",direct,0.2,tdpa,false,", 0),
            0U)
      << row;
  EXPECT_NE(table.json_row(e.points[2], outcome(1.0)).find("\"passivity\": \"tdpa\""),
            std::string::npos);
  const std::string out = (dir_ / "p-out").string();
  {
    SweepStore store(out, header, e.points);
    for (std::size_t i = 0; i < 5; ++i) {
      store.append(e.points[i], table.csv_row(e.points[i], outcome(1.0)),
                   table.json_row(e.points[i], outcome(1.0)));
    }
  }
  const SweepStore again(out, header, e.points);
  EXPECT_EQ(again.rows_reused(), 5U);
  EXPECT_TRUE(again.finished(e.points[4]));
  EXPECT_FALSE(again.finished(e.points[5]));
}

TEST_F(Store, ARerunReusesFinishedPointsAndFinalizeOrdersThem) {
  const SweepTable table(experiment_);
  {
    SweepStore store((dir_ / "out").string(), table.csv_header(), points_);
    EXPECT_EQ(store.rows_reused(), 0U);
    // Out of order, as parallel workers finish.
    store.append(points_[2], table.csv_row(points_[2], outcome(3)),
                 table.json_row(points_[2], outcome(3)));
    store.append(points_[0], table.csv_row(points_[0], outcome(1)),
                 table.json_row(points_[0], outcome(1)));
  }
  EXPECT_EQ(lines("results.csv"), 3U) << "header + 2 rows, flushed without finalize";
  SweepStore again((dir_ / "out").string(), table.csv_header(), points_);
  EXPECT_EQ(again.rows_reused(), 2U);
  EXPECT_TRUE(again.finished(points_[0]));
  EXPECT_FALSE(again.finished(points_[1]));
  EXPECT_TRUE(again.finished(points_[2]));
  EXPECT_EQ(again.finalize(), 2U);
  const std::string csv = read("results.csv");
  EXPECT_LT(csv.find("\n0,direct|"), csv.find("\n2,direct|")) << "rewritten in point order";
  EXPECT_EQ(read("results.jsonl").rfind("{\"index\": 0, \"key\": \"direct|", 0), 0U);
}

TEST_F(Store, ACutLastLineIsRunAgainNotReused) {
  const SweepTable table(experiment_);
  {
    SweepStore store((dir_ / "out").string(), table.csv_header(), points_);
    store_points(store, 3);
  }
  // A crash in the middle of writing point 2's CSV row.
  std::string csv = read("results.csv");
  csv.resize(csv.size() - 10);
  std::ofstream(dir_ / "out" / "results.csv", std::ios::trunc) << csv;
  SweepStore again((dir_ / "out").string(), table.csv_header(), points_);
  EXPECT_EQ(again.rows_reused(), 2U);
  EXPECT_FALSE(again.finished(points_[2]));
  EXPECT_EQ(lines("results.csv"), 3U) << "the cut row is gone from the file";
  EXPECT_EQ(lines("results.jsonl"), 2U) << "and its JSON twin too";
}

TEST_F(Store, AChangedPointOrLayoutIsNotReused) {
  const SweepTable table(experiment_);
  {
    SweepStore store((dir_ / "out").string(), table.csv_header(), points_);
    store_points(store, 4);
  }
  std::vector<SweepPoint> changed = points_;
  changed[1].digest = "0000000000000000";
  SweepStore again((dir_ / "out").string(), table.csv_header(), changed);
  EXPECT_EQ(again.rows_reused(), 3U);
  EXPECT_EQ(again.rows_discarded(), 1U);
  EXPECT_FALSE(again.finished(changed[1]));
  SweepStore other((dir_ / "out").string(), table.csv_header() + ",extra", points_);
  EXPECT_EQ(other.rows_reused(), 0U) << "another column layout";
}

TEST(IsDiverged, NonFiniteOrFasterThanTheDivergenceSpeed) {
  Metrics m;
  m.max_abs_velocity_mps = 0.005;
  EXPECT_FALSE(is_diverged(m, 0.01));
  m.max_abs_velocity_mps = 0.011;
  EXPECT_TRUE(is_diverged(m, 0.01));
  m.max_abs_velocity_mps = 0.0;
  m.finite = false;
  EXPECT_TRUE(is_diverged(m, 0.01));
}

TEST(ProgressText, BarLineAndEta) {
  Progress p{.done = 45, .total = 150, .skipped = 15, .elapsed_s = 6.0};
  EXPECT_DOUBLE_EQ(eta_s(p), 6.0 / 30 * 105) << "the pace of points run, not skipped";
  EXPECT_EQ(progress_bar(p, 10), "[###.......] 45/150  30%  0:06 elapsed  ETA 0:21");
  EXPECT_EQ(progress_line("sweep", p), "sweep: 45/150 points (30%), 0:06 elapsed, ETA 0:21");
  EXPECT_EQ(format_duration(3725), "1:02:05");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(eta_s(Progress{.done = 0, .total = 3}), -1.0);
}

}  // namespace
}  // namespace ffteleop
