// The tune section of an experiment file (lab/tune/tune_spec; docs/tuning.md
// §2): what it reads, and every refusal located at file:line:column before
// anything runs; the points of an evaluation (keys, digests, base values for
// the controllers a parameter does not apply to).
#include "lab/tune/tune_spec.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

class TuneFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffteleop-tune-spec-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) {
    const std::string path = (dir_ / "t.pbtxt").string();
    std::ofstream(path) << text;
    return path;
  }

  // The error message of loading `text`, with the file's path replaced by "t".
  std::string error_of(const std::string& text) {
    const std::string path = write(text);
    try {
      load_tune(path);
    } catch (const ConfigError& e) {
      std::string message = e.what();
      if (message.starts_with(path)) message = "t" + message.substr(path.size());
      return message;
    }
    return "(no error)";
  }

  fs::path dir_;
};

constexpr const char* kGood = R"(name: "good"
controllers: "direct" controllers: "backstepping" controllers: "tuning"
scenario { simulation { duration_s: 2 } }
tune {
  param { path: "backstepping.g1" from: 0.5 to: 20 scale: LOG controllers: "tuning" }
  param { path: "safety.deadline_misses_to_hold" from: 1 to: 5 }
  objective { name: "claims" claims_distance: true }
  objective { name: "smooth" term { metric: "control_tv_n" controller: "tuning" weight: 10 }
              term { metric: "duration_s" target: 1.7 } }
  constraint { metric: "max_abs_fc_dot_nps" max: 10 }
  search { global: "GN_ISRES" local: "LN_SBPLX" starts: 3 seed: 7 global_evaluations: 50
           local_evaluations: 20 tolerance: 1e-3 }
}
)";

TEST_F(TuneFile, ReadsEverything) {
  const TuneExperiment t = load_tune(write(kGood));
  ASSERT_EQ(t.spec.params.size(), 2u);
  const tune::Param& g1 = t.spec.params[0];
  EXPECT_EQ(g1.path, "backstepping.g1");
  EXPECT_EQ(g1.scale, tune::Scale::kLog);
  EXPECT_FALSE(g1.integer);
  EXPECT_EQ(g1.controllers, (std::vector<std::string>{"tuning"}));
  EXPECT_EQ(g1.base, t.experiment.scenario.backstepping.g1);
  EXPECT_TRUE(t.spec.params[1].integer);  // an int field
  ASSERT_EQ(t.spec.objectives.size(), 2u);
  EXPECT_TRUE(t.spec.objectives[0].claims_distance);
  EXPECT_EQ(t.spec.objectives[0].weight, 1.0);
  EXPECT_EQ(t.spec.objectives[1].weight, 0.0);
  ASSERT_EQ(t.spec.objectives[1].terms.size(), 2u);
  EXPECT_EQ(*t.spec.objectives[1].terms[0].controller, "tuning");
  EXPECT_EQ(*t.spec.objectives[1].terms[1].target, 1.7);
  EXPECT_EQ(t.spec.search.global, "GN_ISRES");
  EXPECT_EQ(t.spec.search.local, "LN_SBPLX");
  EXPECT_EQ(t.spec.search.starts, 3);
  EXPECT_EQ(t.spec.search.seed, 7u);
  EXPECT_EQ(t.spec.search.tolerance, 1e-3);
}

TEST_F(TuneFile, PointsKeepBaseValuesWhereAParameterDoesNotApply) {
  const TuneExperiment t = load_tune(write(kGood));
  const SweepPoint c = tune_point(t, "tuning", {2.5, 3});
  EXPECT_EQ(c.key, "tuning|backstepping.g1=2.5|safety.deadline_misses_to_hold=3");
  EXPECT_EQ(c.scenario.backstepping.g1, 2.5);
  EXPECT_EQ(c.scenario.safety.deadline_misses_to_hold, 3);
  EXPECT_EQ(c.digest, point_digest(c.key, c.scenario, c.link, t.experiment.divergence_speed_mps));
  const SweepPoint a = tune_point(t, "direct", {2.5, 3});
  EXPECT_EQ(a.key, "direct|safety.deadline_misses_to_hold=3");
  EXPECT_EQ(a.scenario.backstepping.g1, t.experiment.scenario.backstepping.g1);
  // The same scenario as a one-point sweep of it gets the sweep's digest.
  const SweepPoint a2 = tune_point(t, "direct", {9, 3});
  EXPECT_EQ(a2.digest, a.digest);
  EXPECT_NE(tune_point(t, "tuning", {9, 3}).digest, c.digest);
}

TEST_F(TuneFile, LocatedRefusals) {
  const std::string head =
      "controllers: \"direct\" controllers: \"backstepping\" "
      "controllers: \"tuning\"\n";
  const auto tune_with = [&](const std::string& param,
                             const std::string& rest = "objective { claims_distance: true }") {
    return error_of(head + "tune {\n" + param + "\n" + rest + "\n}\n");
  };
  EXPECT_EQ(tune_with("param { path: \"backstepping.g1\" from: 3 to: 3 }"),
            "t:3:41: tune param backstepping.g1 to = 3: must be above from = 3");
  EXPECT_EQ(tune_with("param { path: \"backstepping.g1\" from: 0 to: 3 scale: LOG }"),
            "t:3:33: tune param backstepping.g1 from = 0: must be > 0");
  EXPECT_EQ(tune_with("param { path: \"link.forward_delay_s\" from: 0 to: 3 scale: LOG }"),
            "t:3:38: tune param link.forward_delay_s from = 0: scale LOG needs from > 0");
  EXPECT_EQ(tune_with("param { path: \"simulation.duration_s\" from: -1 to: 3 }"),
            "t:3:39: tune param simulation.duration_s from = -1: must be in (0, 1e+05]");
  EXPECT_EQ(tune_with("param { path: \"backstepping.g7\" from: 1 to: 3 }"),
            "t:3:9: tune param path = \"backstepping.g7\": no such scenario field (see "
            "--print-config)");
  EXPECT_EQ(tune_with("param { path: \"passivity.method\" from: 1 to: 3 }"),
            "t:3:9: tune param path = \"passivity.method\": not a number field");
  EXPECT_EQ(tune_with("param { path: \"backstepping.g1\" from: 1 to: 3 }\n"
                      "param { path: \"backstepping.g1\" from: 1 to: 2 }"),
            "t:4:9: tune param path = \"backstepping.g1\": given twice");
  EXPECT_EQ(tune_with("param { path: \"safety.deadline_misses_to_hold\" from: 1.5 to: 3 }"),
            "t:3:48: tune param safety.deadline_misses_to_hold from = 1.5: must be a whole "
            "number (an integer field)");
  EXPECT_EQ(tune_with("param { path: \"backstepping.g1\" from: 1 to: 3 controllers: \"dirct\" }"),
            "t:3:47: tune param backstepping.g1 controllers = \"dirct\": not one of the file's "
            "controllers (direct, backstepping, tuning)");
  const std::string g1 = "param { path: \"backstepping.g1\" from: 1 to: 3 }";
  EXPECT_EQ(tune_with(g1, "objective { name: \"x\" }"),
            "t:4:1: tune objective x: empty (give claims_distance: true or a term)");
  EXPECT_EQ(tune_with(g1, ""), "t:2:1: tune objective: none given (one or two)");
  EXPECT_EQ(
      tune_with(g1, "objective { term { metric: \"rise_time\" } }"),
      "t:4:20: tune objective objective1 term metric = \"rise_time\": unknown metric "
      "(known: " +
          [] {
            std::string known;
            for (const std::string& n : tune::metric_names()) {
              known += (known.empty() ? "" : ", ") + n;
            }
            return known;
          }() +
          ")");
  EXPECT_EQ(
      tune_with(g1, "objective { claims_distance: true }\nconstraint { metric: \"speed\" max: 1 }")
          .substr(0, 56),
      "t:5:14: tune constraint metric = \"speed\": unknown metric");
  EXPECT_EQ(tune_with(g1, "objective { claims_distance: true }\nsearch { global: \"GN_FOO\" }")
                .substr(0, 67),
            "t:5:10: tune search global = \"GN_FOO\": unknown NLopt algorithm here");
  EXPECT_EQ(tune_with(g1, "objective { claims_distance: true }\nsearch { local: \"LN_PRAXIS\" }")
                .substr(0, 69),
            "t:5:10: tune search local = \"LN_PRAXIS\": unknown NLopt algorithm here");
  EXPECT_EQ(error_of("controllers: \"tuning\"\ntune { param { path: \"backstepping.g1\" from: 1 "
                     "to: 3 }\nobjective { claims_distance: true } }\n")
                .substr(0, 85),
            "t:3:13: tune objective objective1 claims_distance = true: needs the controllers "
            "playi");
  EXPECT_EQ(error_of("name: \"x\"\n"),
            "t: tune: no tune section (docs/tuning.md; `ffteleop "
            "sweep` runs a file without one)");
  EXPECT_EQ(error_of("axis { name: \"d\" set { field: \"link.forward_delay_s\" } values: [0] }\n"
                     "tune { " +
                     g1 + " objective { claims_distance: true } }\n"),
            "t:1:1: axis: a tune file has no axis (the tune section's params are what varies)");
}

}  // namespace
}  // namespace ffteleop
