#include "common/edge/config/scenario_io.hpp"

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <type_traits>

#include "common/edge/config/scenario_proto.hpp"
#include "common/edge/config/scenario_schema.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;
namespace pb = google::protobuf;

// Each test gets a fresh directory under gtest's temp dir, removed afterwards.
class ScenarioIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name() + "." +
                       std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::path(::testing::TempDir()) / name;
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write_file(const std::string& contents) {
    const std::string path = (dir_ / "scenario.pbtxt").string();
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }

  fs::path dir_;
};

// The message of the ConfigError `f` throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// Field-by-field comparison through the schema (Scenario has no operator==);
// returns the paths that differ.
std::set<std::string> differing_paths(const Scenario& a, const Scenario& b) {
  Scenario ca = a;
  Scenario cb = b;
  const auto fa = scenario_schema::fields(ca);
  const auto fb = scenario_schema::fields(cb);
  std::set<std::string> differ;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    const bool same = std::visit(
        [](auto* x, auto* y) {
          if constexpr (std::is_same_v<decltype(x), decltype(y)>) {
            return *x == *y;
          } else {
            return false;
          }
        },
        fa[i].target, fb[i].target);
    if (!same) differ.insert(fa[i].path);
  }
  return differ;
}

// Every field different from the defaults and from each other, so that a field
// read into the wrong place shows. Not a valid scenario.
Scenario distinct_scenario() {
  Scenario s;
  double next = 1.0;
  for (const auto& f : scenario_schema::fields(s)) {
    next += 0.123456789012345;
    if (auto* d = std::get_if<double*>(&f.target)) **d = next;
    if (auto* i = std::get_if<int*>(&f.target)) **i = static_cast<int>(next * 100);
    if (auto* m = std::get_if<CommandFilterMode*>(&f.target)) **m = CommandFilterMode::kExact;
    if (auto* g = std::get_if<WaveGuard*>(&f.target)) **g = WaveGuard::kNone;
    if (auto* t = std::get_if<std::string*>(&f.target)) **t = "distinct \"quoted\" \\ name";
  }
  return s;
}

void expect_all_present(const pb::Message& m, const std::string& prefix) {
  const pb::Descriptor* d = m.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string path = prefix + f->name();
    ASSERT_TRUE(m.GetReflection()->HasField(m, f)) << path << " is not in the schema";
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      expect_all_present(m.GetReflection()->GetMessage(m, f), path + ".");
    }
  }
}

TEST(ScenarioSchema, CoversEveryProtoFieldAndRoundTripsEachOne) {
  const Scenario s = distinct_scenario();
  const config::Scenario proto = to_proto(s);
  expect_all_present(proto, "");

  config::Scenario parsed;
  ASSERT_TRUE(pb::TextFormat::ParseFromString(to_text(s), &parsed));
  EXPECT_EQ(differing_paths(from_proto(parsed, Scenario{}), s), std::set<std::string>{});
}

TEST(ScenarioPresets, AreValidAndDifferOnlyWhereDocumented) {
  EXPECT_EQ(preset_names(), (std::vector<std::string>{"paper", "paper-calibrated"}));
  for (const std::string& name : preset_names()) {
    EXPECT_EQ(error_of([&] { validate(preset_scenario(name), "preset"); }), "") << name;
    EXPECT_EQ(preset_scenario(name).name, name);
  }
  EXPECT_EQ(differing_paths(preset_scenario("paper"), Scenario{}), std::set<std::string>{});

  const Scenario calibrated = preset_scenario("paper-calibrated");
  EXPECT_EQ(differing_paths(calibrated, Scenario{}),
            (std::set<std::string>{"name", "backstepping.beta_eps", "backstepping.beta_alpha"}));
  EXPECT_EQ(calibrated.backstepping.beta_eps, 1e4);
  EXPECT_EQ(calibrated.backstepping.beta_alpha, 1e4);
}

TEST(ScenarioPresets, UnknownNameListsTheKnownOnes) {
  EXPECT_EQ(error_of([] { preset_scenario("fast"); }),
            "preset: fast: unknown preset (known: paper, paper-calibrated)");
}

TEST_F(ScenarioIo, PresetsRoundTripThroughText) {
  for (const std::string& name : preset_names()) {
    const Scenario s = preset_scenario(name);
    // Over a base that differs everywhere, so every field must come from the file.
    const Scenario loaded = load_scenario_file(write_file(to_text(s)), distinct_scenario());
    EXPECT_EQ(differing_paths(loaded, s), std::set<std::string>{}) << name;
    EXPECT_EQ(to_text(loaded), to_text(s));
  }
}

TEST_F(ScenarioIo, PrintsEveryFieldByItsPath) {
  const std::string text = to_text(Scenario{});
  EXPECT_NE(text.find("name: \"paper\"\n"), std::string::npos);
  EXPECT_NE(text.find("environment {\n"), std::string::npos);
  EXPECT_NE(text.find("  wall_stiffness_n_per_m: 150\n"), std::string::npos);
  EXPECT_NE(text.find("  mode: FILTERED\n"), std::string::npos);
  EXPECT_NE(text.find("  rbf_eps {\n    position_m {\n      min: 0\n      max: 0.015\n"
                      "      count: 7\n"),
            std::string::npos);
}

TEST_F(ScenarioIo, FileMergesOverBase) {
  const std::string path = write_file(
      "# two changes\n"
      "environment { wall_stiffness_n_per_m: 120 }\n"
      "command_filter {\n  mode: EXACT\n}\n");
  const Scenario base = preset_scenario("paper-calibrated");
  const Scenario s = load_scenario_file(path, base);
  EXPECT_EQ(differing_paths(s, base),
            (std::set<std::string>{"environment.wall_stiffness_n_per_m", "command_filter.mode"}));
  EXPECT_EQ(s.environment.wall_stiffness_n_per_m, 120.0);
  EXPECT_EQ(s.command_filter.mode, CommandFilterMode::kExact);
  EXPECT_EQ(s.backstepping.beta_eps, 1e4);
}

TEST_F(ScenarioIo, EmptyFileGivesBase) {
  const Scenario base = preset_scenario("paper-calibrated");
  for (const std::string contents : {"", "# nothing but a comment\n\n"}) {
    EXPECT_EQ(differing_paths(load_scenario_file(write_file(contents), base), base),
              std::set<std::string>{});
  }
}

TEST_F(ScenarioIo, ValidationErrorPointsAtTheLineOfTheField) {
  const std::string path =
      write_file("# stiffness\nenvironment {\n    wall_stiffness_n_per_m: -1\n}\n");
  EXPECT_EQ(error_of([&] { load_scenario_file(path, Scenario{}); }),
            path + ":3:5: environment.wall_stiffness_n_per_m = -1: must be > 0");
}

TEST_F(ScenarioIo, RelationErrorPointsAtTheFieldTheFileSets) {
  const std::string path = write_file("backstepping {\n  p_max: 0.5\n}\n");
  EXPECT_EQ(error_of([&] { load_scenario_file(path, Scenario{}); }),
            path + ":2:3: backstepping.p_min = 1: must be < backstepping.p_max (0.5)");
}

TEST(ScenarioOverride, SetsADouble) {
  Scenario s;
  apply_override(s, "environment.wall_stiffness_n_per_m=120");
  EXPECT_EQ(s.environment.wall_stiffness_n_per_m, 120.0);
  EXPECT_EQ(differing_paths(s, Scenario{}),
            std::set<std::string>{"environment.wall_stiffness_n_per_m"});
}

TEST(ScenarioOverride, SetsAnEnum) {
  Scenario s;
  apply_override(s, "command_filter.mode=EXACT");
  EXPECT_EQ(s.command_filter.mode, CommandFilterMode::kExact);
}

TEST(ScenarioOverride, SetsAnRbfAxisField) {
  Scenario s;
  apply_override(s, "backstepping.rbf_eps.desired_force_n.count=5");
  apply_override(s, "backstepping.rbf_alpha.velocity_mps.max=0.006");
  EXPECT_EQ(s.backstepping.rbf_eps.axes[1].count, 5);
  EXPECT_EQ(s.backstepping.rbf_alpha.axes[1].max, 0.006);
  EXPECT_EQ(differing_paths(s, Scenario{}),
            (std::set<std::string>{"backstepping.rbf_eps.desired_force_n.count",
                                   "backstepping.rbf_alpha.velocity_mps.max"}));
}

TEST(ScenarioOverride, SetsAStringVerbatim) {
  Scenario s;
  apply_override(s, "name=stiff wall, run 2");
  EXPECT_EQ(s.name, "stiff wall, run 2");
}

TEST(ScenarioOverride, AcceptsADelayThatIsNotAMultipleOfTheStep) {
  Scenario s;
  apply_override(s, "link.forward_delay_s = 0.1234567");
  EXPECT_EQ(s.link.forward_delay_s, 0.1234567);
}

TEST(ScenarioOverride, ValidatesOnceAfterAllAssignments) {
  Scenario s;
  // p_min = 6 alone would be above p_max = 5.
  EXPECT_EQ(error_of([&] { apply_override(s, "backstepping.p_min=6"); }),
            "--set: backstepping.p_min = 6: must be < backstepping.p_max (5)");
  apply_overrides(
      s, {"backstepping.p_min=6", "backstepping.p_max=10", "backstepping.p_hat_initial=7"});
  EXPECT_EQ(s.backstepping.p_min, 6.0);
  EXPECT_EQ(s.backstepping.p_max, 10.0);
  EXPECT_EQ(s.backstepping.p_hat_initial, 7.0);
}

TEST(ScenarioOverride, LeavesTheScenarioUnchangedOnError) {
  Scenario s;
  EXPECT_NE(error_of([&] { apply_overrides(s, {"plant.mass_kg=2", "plant.mass_kg=-2"}); }), "");
  EXPECT_EQ(differing_paths(s, Scenario{}), std::set<std::string>{});
}

TEST(ScenarioValidate, RejectsAnUnknownEnumValueInAStruct) {
  Scenario s;
  s.command_filter.mode = static_cast<CommandFilterMode>(7);
  EXPECT_EQ(error_of([&] { validate(s, "test"); }),
            "test: command_filter.mode = 7: must be FILTERED or EXACT");
}

TEST(ScenarioValidate, KeepsMessagesOnOneLine) {
  Scenario s;
  s.name = "two\nlines";
  EXPECT_EQ(error_of([&] { validate(s, "test"); }),
            "test: name = \"two\\x0alines\": must not contain control characters");
}

// A malformed input and the whole message it must produce. Protobuf's own
// syntax errors point at the token after the offending one; our checks point
// at the field's name.
struct Malformed {
  enum class Kind { kFile, kSet, kMissingFile, kDirectory };
  std::string name;
  Kind kind;
  std::string input;     // file contents or the --set argument
  std::string expected;  // the message after the source (file path or "--set")
};

void PrintTo(const Malformed& c, std::ostream* os) { *os << c.name; }

std::vector<Malformed> malformed_inputs() {
  using K = Malformed::Kind;
  return {
      {"UnknownField", K::kFile, "plant {\n  mass_kg: 1\n}\nenvironment {\n  wall_stifness: 3\n}\n",
       ":5:16: Message type \"ffteleop.config.Environment\" has no field named \"wall_stifness\"."
       " Did you mean \"wall_stiffness_n_per_m\"?"},
      {"UnknownTopLevelField", K::kFile, "plants { mass_kg: 1 }",
       ":1:8: Message type \"ffteleop.config.Scenario\" has no field named \"plants\"."
       " Did you mean \"plant\"?"},
      {"SyntaxError", K::kFile, "plant {\n  mass_kg 0.5\n}\n",
       ":2:11: Expected \":\", found \"0.5\"."},
      {"UnclosedBrace", K::kFile, "plant {\n  mass_kg: 0.5\n", ":3:1: Expected identifier, got: "},
      {"FieldTwice", K::kFile, "plant { mass_kg: 1 mass_kg: 2 }",
       ":1:27: Non-repeated field \"mass_kg\" is specified multiple times."},
      {"NaN", K::kFile, "plant { mass_kg: nan }", ":1:9: plant.mass_kg = nan: must be finite"},
      {"Inf", K::kFile, "environment {\n  wall_stiffness_n_per_m: -inf\n}\n",
       ":2:3: environment.wall_stiffness_n_per_m = -inf: must be finite"},
      {"Overflow", K::kFile, "link { forward_delay_s: 1e400 }",
       ":1:8: link.forward_delay_s = inf: must be finite"},
      {"NegativeMass", K::kFile, "plant { mass_kg: -0.5 }",
       ":1:9: plant.mass_kg = -0.5: must be > 0"},
      {"ZeroStep", K::kFile, "simulation { step_s: 0 }",
       ":1:14: simulation.step_s = 0: must be in (0, 0.1]"},
      {"StepLongerThanRun", K::kFile, "simulation { duration_s: 0.05 step_s: 0.1 }",
       ":1:31: simulation.step_s = 0.1: must be <= simulation.duration_s (0.05)"},
      {"PHatAboveBounds", K::kFile, "backstepping { p_hat_initial: 6 }",
       ":1:16: backstepping.p_hat_initial = 6: must be in [backstepping.p_min, "
       "backstepping.p_max] = [1, 5]"},
      {"PMinAtPMax", K::kFile, "backstepping { p_min: 5 }",
       ":1:16: backstepping.p_min = 5: must be < backstepping.p_max (5)"},
      {"TissueDeeperThanWall", K::kFile, "environment { tissue_depth_m: 0.02 }",
       ":1:15: environment.tissue_depth_m = 0.02: must be < environment.wall_position_m (0.015)"},
      {"NegativeDelay", K::kFile, "link { backward_delay_s: -0.1 }",
       ":1:8: link.backward_delay_s = -0.1: must be in [0, 10]"},
      {"WrongEnumName", K::kFile, "command_filter { mode: SMOOTH }",
       ":1:31: Unknown enumeration value of \"SMOOTH\" for field \"mode\"."},
      {"WrongEnumNumber", K::kFile, "command_filter { mode: 7 }",
       ":1:18: command_filter.mode = 7: must be FILTERED or EXACT"},
      {"ZeroAxisCount", K::kFile, "backstepping { rbf_eps { position_m { count: 0 } } }",
       ":1:39: backstepping.rbf_eps.position_m.count = 0: must be in [1, 1000]"},
      {"AxisMinAboveMax", K::kFile, "backstepping { rbf_alpha { velocity_mps { min: 0.01 } } }",
       ":1:43: backstepping.rbf_alpha.velocity_mps.min = 0.01: must be < "
       "backstepping.rbf_alpha.velocity_mps.max (0.004)"},
      {"TooManyCentres", K::kFile,
       "backstepping { rbf_eps {\n position_m { count: 1000 }\n desired_force_n { count: 1000 } } "
       "}",
       ":2:15: backstepping.rbf_eps = 1000 x 1000 x 3 centres: must be at most 100000"},
      {"EmptyName", K::kFile, "name: \"\"", ":1:1: name = \"\": must not be empty"},
      {"OverOneMiB", K::kFile, std::string((1 << 20) + 1, '#'),
       ": file is larger than 1 MiB (1048576 bytes)"},
      {"MissingFile", K::kMissingFile, "", ": cannot open: No such file or directory"},
      {"Directory", K::kDirectory, "", ": cannot read: Is a directory"},
      {"SetWithoutEquals", K::kSet, "plant.mass_kg", ": plant.mass_kg: expected PATH=VALUE"},
      {"SetUnknownPath", K::kSet, "environment.wall_stifness=3",
       ": environment.wall_stifness: unknown field (did you mean "
       "environment.wall_stiffness_n_per_m?)"},
      {"SetPathWithoutUnits", K::kSet, "environment.wall_stiffness=3",
       ": environment.wall_stiffness: unknown field (did you mean "
       "environment.wall_stiffness_n_per_m?)"},
      {"SetPathWithoutSection", K::kSet, "mass_kg=3",
       ": mass_kg: unknown field (did you mean plant.mass_kg?)"},
      {"SetUnrelatedPath", K::kSet, "colour=blue", ": colour: unknown field"},
      {"SetPathIntoAScalar", K::kSet, "plant.mass_kg.value=1",
       ": plant.mass_kg.value: unknown field (did you mean plant.mass_kg?)"},
      {"SetGroup", K::kSet, "backstepping.rbf_eps=3",
       ": backstepping.rbf_eps: is a group of fields, not a value (set e.g. "
       "backstepping.rbf_eps.position_m.min)"},
      {"SetNonNumericDouble", K::kSet, "plant.mass_kg=heavy",
       ": plant.mass_kg = heavy: Expected double, got: heavy"},
      {"SetTrailingText", K::kSet, "plant.mass_kg=1 kg",
       ": plant.mass_kg = 1 kg: unexpected text after the value"},
      {"SetEmptyValue", K::kSet, "plant.mass_kg=", ": plant.mass_kg = : Expected double, got: "},
      {"SetWrongEnum", K::kSet, "command_filter.mode=SMOOTH",
       ": command_filter.mode = SMOOTH: Unknown enumeration value of \"SMOOTH\" for field "
       "\"mode\"."},
      {"SetFractionalCount", K::kSet, "backstepping.rbf_eps.position_m.count=2.5",
       ": backstepping.rbf_eps.position_m.count = 2.5: Expected integer, got: 2.5"},
      {"SetAxisCountTooLarge", K::kSet, "backstepping.rbf_alpha.control_force_n.count=1001",
       ": backstepping.rbf_alpha.control_force_n.count = 1001: must be in [1, 1000]"},
      {"SetNaN", K::kSet, "operator_model.desired_velocity_mps=nan",
       ": operator_model.desired_velocity_mps = nan: must be finite"},
      {"SetDelayTooLong", K::kSet, "link.forward_delay_s=11",
       ": link.forward_delay_s = 11: must be in [0, 10]"},
  };
}

class MalformedInput : public ScenarioIo, public ::testing::WithParamInterface<Malformed> {};

TEST_P(MalformedInput, IsRejectedWithItsMessage) {
  const Malformed& c = GetParam();
  Scenario s;
  std::string source;
  std::string message;
  switch (c.kind) {
    case Malformed::Kind::kFile:
      source = write_file(c.input);
      message = error_of([&] { load_scenario_file(source, s); });
      break;
    case Malformed::Kind::kMissingFile:
      source = (dir_ / "missing.pbtxt").string();
      message = error_of([&] { load_scenario_file(source, s); });
      break;
    case Malformed::Kind::kDirectory:
      source = dir_.string();
      message = error_of([&] { load_scenario_file(source, s); });
      break;
    case Malformed::Kind::kSet:
      source = "--set";
      message = error_of([&] { apply_override(s, c.input); });
      break;
  }
  EXPECT_EQ(message, source + c.expected);
}

INSTANTIATE_TEST_SUITE_P(Table, MalformedInput, ::testing::ValuesIn(malformed_inputs()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ffteleop
