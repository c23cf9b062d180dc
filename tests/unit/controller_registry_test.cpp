// The controller registry (docs/controllers.md): the names every command line,
// file and report takes, and what each registered controller declares.
#include "common/core/control/controller_registry.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "common/core/metrics/claims.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {
namespace {

TEST(ControllerRegistry, NamesAreUniqueAndEveryEntryIsComplete) {
  std::set<std::string> seen;
  for (const ControllerEntry& e : controller_registry().entries()) {
    SCOPED_TRACE(std::string(e.name));
    EXPECT_TRUE(seen.insert(std::string(e.name)).second) << "registered twice";
    EXPECT_NE(e.name, "all");  // "all" selects every registered one
    EXPECT_FALSE(e.description.empty());
    EXPECT_FALSE(e.parameter_section.empty());
    ASSERT_NE(e.make, nullptr);
  }
}

TEST(ControllerRegistry, ThePapersThreeAreRegisteredWithTheirRoles) {
  ASSERT_NE(controller_for_role("A"), nullptr);
  ASSERT_NE(controller_for_role("B"), nullptr);
  ASSERT_NE(controller_for_role("C"), nullptr);
  EXPECT_EQ(controller_for_role("A")->name, "direct");
  EXPECT_EQ(controller_for_role("B")->name, "backstepping");
  EXPECT_EQ(controller_for_role("C")->name, "tuning");
  EXPECT_EQ(controller_for_role("D"), nullptr);
  EXPECT_EQ(claim_roles_text(), "A `direct`, B `backstepping`, C `tuning`");
}

TEST(ControllerRegistry, AllIsEveryRegisteredOneInOrderAndUnknownNamesListThem) {
  EXPECT_EQ(resolve_controller_names("all"), controller_registry().names());
  EXPECT_EQ(resolve_controller_names("tuning"), std::vector<std::string>{"tuning"});
  try {
    resolve_controller_names("tunning");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("unknown controller 'tunning'"), std::string::npos) << message;
    for (const std::string& name : controller_registry().names()) {
      EXPECT_NE(message.find(name), std::string::npos) << message;
    }
  }
  EXPECT_THROW(make_controller("tunning", Scenario{}), std::invalid_argument);
  EXPECT_THROW(Simulator(Scenario{}, "tunning"), std::invalid_argument);
  EXPECT_EQ(controller_choices(), controller_registry().joined_names(" | ") + " | all");
}

// What every registered controller declares, checked through SlaveSystem.
TEST(ControllerRegistry, EveryControllerStepsAndFillsItsDeclaredDiagnostics) {
  const Scenario scenario;
  for (const ControllerEntry& e : controller_registry().entries()) {
    SCOPED_TRACE(std::string(e.name));
    SlaveSystem slave(scenario, e.make(scenario));
    EXPECT_LE(slave.diagnostic_specs().size(), static_cast<std::size_t>(kMaxDiagnostics));
    std::set<std::string> names;
    for (const DiagnosticSpec& d : slave.diagnostic_specs()) {
      EXPECT_TRUE(names.insert(std::string(d.name)).second) << d.name << " twice";
    }
    ForceCommand command;
    command.force_n = 0.002;
    for (int k = 0; k < 200; ++k) {
      const SlaveOutput out = slave.output(command);
      EXPECT_TRUE(is_finite(out));
      const std::span<const double> d = slave.diagnostics(command);
      ASSERT_EQ(d.size(), slave.diagnostic_specs().size());
      for (double v : d) EXPECT_TRUE(std::isfinite(v));
      slave.step(command, scenario.simulation.step_s);
    }
  }
}

TEST(ControllerRegistry, TheBacksteppingControllersKeepTheTraceColumnNames) {
  // lab/scripts and older traces know these columns by name.
  const std::vector<std::string> expected = {"s_mps", "z_n",        "alpha_n",
                                             "p_hat", "w_eps_norm", "w_alpha_norm"};
  for (const char* name : {"backstepping", "tuning"}) {
    const auto c = make_controller(name, Scenario{});
    std::vector<std::string> got;
    for (const DiagnosticSpec& d : c->diagnostic_specs()) got.emplace_back(d.name);
    EXPECT_EQ(got, expected) << name;
    EXPECT_FALSE(c->has_direct_feedthrough()) << name;
  }
  EXPECT_TRUE(make_controller("direct", Scenario{})->has_direct_feedthrough());
}

TEST(ControllerMetrics, KeepsRegistryOrderAndClaimsNeedEveryRole) {
  ControllerMetrics m;
  Metrics a, b, c;
  a.rise_time_s = 1.0;
  c.rise_time_s = 3.0;
  m.put("tuning", c);
  m.put("direct", a);
  m.put("unregistered", Metrics{});
  ASSERT_EQ(m.runs.size(), 3u);
  EXPECT_EQ(m.runs[0].controller, "direct");
  EXPECT_EQ(m.runs[1].controller, "tuning");
  EXPECT_EQ(m.runs[2].controller, "unregistered");
  EXPECT_FALSE(has_paper_roles(m));
  for (const ClaimCheck& check : check_claims(m)) {
    EXPECT_EQ(check.verdict, ClaimVerdict::kUndefined) << check.claim;
    EXPECT_NE(check.note.find("`backstepping`"), std::string::npos) << check.note;
  }
  m.put("backstepping", b);
  EXPECT_TRUE(has_paper_roles(m));
  EXPECT_EQ(m.runs[1].controller, "backstepping");
  EXPECT_EQ(check_claims(m).front().measured, 3.0);  // C's rise time
}

}  // namespace
}  // namespace ffteleop
