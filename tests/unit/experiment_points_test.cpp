// An experiment's explicit `point` list (idl/experiment.proto, docs/cluster.md
// §5): the file that `ffteleop tune --slurm` writes for a round gives the
// tune's own points (keys, digests, scenarios, impairments), so a round run as
// sweep shards stores the rows a local tune would; and what such a file refuses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/edge/config/scenario_io.hpp"
#include "lab/sweep/experiment.hpp"
#include "lab/sweep/shard.hpp"
#include "lab/tune/tune_spec.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

class ExplicitPoints : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffteleop-experiment-points-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  std::string error_of(const std::string& text) {
    const std::string path = write("bad.pbtxt", text);
    try {
      load_experiment(path);
    } catch (const ConfigError& e) {
      std::string message = e.what();
      if (message.starts_with(path)) message = "f" + message.substr(path.size());
      return message;
    }
    return "(no error)";
  }

  fs::path dir_;
};

constexpr const char* kTune = R"(
# a comment the round file does not keep
name: "points-test"
controllers: "direct" controllers: "tuning"
scenario { simulation { duration_s: 2 } }
forward: "delay 40ms 5ms"
tune {
  param { path: "backstepping.lambda" from: 0.1 to: 3 controllers: "tuning" }
  param { path: "link.backward_delay_s" from: 0 to: 0.2 }
  objective { term { metric: "duration_s" } }
}
)";

TEST_F(ExplicitPoints, ARoundFileGivesTheTunesKeysDigestsAndScenarios) {
  const std::string tune_path = write("tune.pbtxt", kTune);
  const TuneExperiment t = load_tune(tune_path);
  // Values that print long (0.1 + 0.2) or short, and the base.
  const std::vector<std::vector<double>> values = {
      {0.1 + 0.2, 0.05}, {2.5, 1.0 / 3.0 * 0.2}, {t.spec.params[0].base, t.spec.params[1].base}};
  std::vector<SweepPoint> expected;
  std::vector<ExplicitPoint> points;
  for (const auto& v : values) {
    for (const std::string& c : t.spec.controllers) {
      expected.push_back(tune_point(t, c, v));
      points.push_back(tune_explicit_point(t, c, v));
    }
  }
  const std::string round =
      write("round.pbtxt", experiment_text_with_points(tune_path, t.experiment.name, points));
  const Experiment e = load_experiment(round);
  EXPECT_EQ(e.name, "points-test");
  EXPECT_TRUE(e.axes.empty());
  ASSERT_EQ(e.points.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(expected[i].key);
    EXPECT_EQ(e.points[i].index, i);
    EXPECT_EQ(e.points[i].controller, expected[i].controller);
    EXPECT_EQ(e.points[i].key, expected[i].key);
    EXPECT_EQ(e.points[i].digest, expected[i].digest);
    EXPECT_EQ(to_text(e.points[i].scenario), to_text(expected[i].scenario));
    ASSERT_TRUE(e.points[i].link.has_value());
    EXPECT_EQ(e.points[i].link->forward.text, expected[i].link->forward.text);
    EXPECT_EQ(e.points[i].link->backward.text, expected[i].link->backward.text);
  }
  // The direct controller takes only the parameter for every controller.
  EXPECT_EQ(e.points[0].key, "direct|link.backward_delay_s=0.05");
  EXPECT_EQ(e.points[1].key,
            "tuning|backstepping.lambda=0.30000000000000004|link.backward_delay_s=0.05");
  EXPECT_EQ(e.divergence_speed_mps, t.experiment.divergence_speed_mps);
  // Shards split it as any sweep: every point in exactly one of 3.
  std::size_t shared = 0;
  for (std::size_t k = 1; k <= 3; ++k) shared += shard_points(e.points, ShardSpec{k, 3}).size();
  EXPECT_EQ(shared, e.points.size());
}

TEST_F(ExplicitPoints, APointWithoutSetsIsTheFilesScenario) {
  const Experiment e = load_experiment(write("p.pbtxt", R"(
controllers: "direct"
scenario { simulation { duration_s: 3 } }
point { controller: "direct" }
point { controller: "direct" set { field: "simulation.duration_s" value: 1.5 } }
)"));
  ASSERT_EQ(e.points.size(), 2U);
  EXPECT_EQ(e.points[0].key, "direct");
  EXPECT_EQ(e.points[0].scenario.simulation.duration_s, 3.0);
  EXPECT_EQ(e.points[1].key, "direct|simulation.duration_s=1.5");
  EXPECT_EQ(e.points[1].scenario.simulation.duration_s, 1.5);
  EXPECT_FALSE(e.points[1].link.has_value());
}

TEST_F(ExplicitPoints, BadPointsAreRefusedWithTheirPlace) {
  EXPECT_EQ(
      error_of("controllers: \"direct\"\naxis { name: \"d_s\" set { field: "
               "\"simulation.duration_s\" } values: [1] }\npoint { controller: \"direct\" }\n"),
      "f:3:1: point: a file gives axes or points, not both");
  EXPECT_EQ(error_of("controllers: \"direct\"\npoint { controller: \"tuning\" }\n"),
            "f:2:9: point controller = \"tuning\": not one of the file's controllers");
  EXPECT_EQ(error_of("controllers: \"direct\"\npoint { controller: \"direct\" set { field: "
                     "\"simulation.duration\" value: 1 } }\n"),
            "f:2:30: point set field = \"simulation.duration\": no such scenario field");
  EXPECT_EQ(error_of("controllers: \"direct\"\npoint { controller: \"direct\" set { field: "
                     "\"passivity.method\" value: 1 } }\n"),
            "f:2:30: point set field = \"passivity.method\": not a number field");
  EXPECT_EQ(error_of("controllers: \"direct\"\npoint { controller: \"direct\"\n"
                     "  set { field: \"simulation.duration_s\" value: 1 }\n"
                     "  set { field: \"simulation.duration_s\" value: 2 } }\n"),
            "f:4:3: point set field = \"simulation.duration_s\": given twice");
  EXPECT_EQ(error_of("controllers: \"direct\"\npoint { controller: \"direct\" }\n"
                     "point { controller: \"direct\" }\n"),
            "f:3:1: point direct: given twice");
  const std::string bad_value = error_of(
      "controllers: \"direct\"\npoint { controller: \"direct\" set { field: "
      "\"simulation.duration_s\" value: -1 } }\n");
  EXPECT_TRUE(bad_value.starts_with("f:2:1: point direct|simulation.duration_s=-1: ")) << bad_value;
}

TEST_F(ExplicitPoints, ATuneFileHasNoPointsAndPassivityNeedsAxes) {
  const std::string path =
      write("t.pbtxt", std::string(kTune) + "point { controller: \"direct\" }\n");
  try {
    load_tune(path);
    ADD_FAILURE() << "a tune file with points loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("point: a tune file has no point list"), std::string::npos)
        << e.what();
  }
  Experiment e = load_experiment(write("p.pbtxt",
                                       "controllers: \"direct\"\n"
                                       "point { controller: \"direct\" }\n"));
  EXPECT_THROW(override_passivity_axis(e, {"none"}), ConfigError);
}

}  // namespace
}  // namespace ffteleop
