// No heap allocation per tick at either end (common/core/site/): after a
// warm-up, SlaveSite::tick/advance and MasterSite::tick/advance allocate
// nothing on the calling thread, for every registered controller and every
// registered passivity layer, through
// acceptance, refusals, a safe hold and the resume (counted with
// tests/support/alloc_counter; no timing is asserted).
#include <gtest/gtest.h>

#include <array>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/model/operator_model_source.hpp"
#include "common/core/site/master_site.hpp"
#include "common/core/site/slave_site.hpp"
#include "tests/support/alloc_counter.hpp"

namespace ffteleop {
namespace {

using testing::AllocationCounter;

constexpr std::int64_t kDtNs = 1'000'000;

// The two ends joined without delay; every 7th tick the slave also gets a
// replay (refused as old), and ticks [1000, 1100) are silent (safe hold,
// then the resume run).
class HoldCounter final : public SlaveSiteEvents {
 public:
  void status_changed(std::int64_t, const SupervisorOutput& safety) override {
    if (safety.status == SlaveStatus::kSafeHold) ++holds;
  }
  int holds = 0;
};

struct Loop {
  explicit Loop(const Scenario& s, const std::string& controller)
      : source(s.operator_model),
        master(s, source, make_master_controller(s), make_master_port(s), {false, 11}),
        slave(s, make_controller(controller, s), make_slave_port(s), {false, 12}) {}

  void tick(std::int64_t k) {
    const std::int64_t now_ns = k * kDtNs;
    std::size_t n_states = 0;
    if (have_state) states[n_states++] = {last_state, true, 0};
    const MasterTick& m = master.tick({now_ns, now_ns, {states.data(), n_states}}, master_events);
    std::size_t n = 0;
    const bool silent = k >= 1000 && k < 1100;
    if (!silent) commands[n++] = {m.command, true, 0};
    if (k % 7 == 0 && have_first) commands[n++] = {first, true, 0};
    if (!have_first) {
      first = m.command;
      have_first = true;
    }
    const SlaveTick& t = slave.tick({now_ns, now_ns, {commands.data(), n}, {}}, slave_events);
    last_state = t.state;
    have_state = true;
    slave.advance(0, slave_events);
    master.advance(0);
  }

  OperatorModelSource source;
  MasterSite master;
  SlaveSite slave;
  MasterSiteEvents master_events;
  HoldCounter slave_events;
  std::array<InboundSample<SlaveState>, 2> states{};
  std::array<InboundSample<ForceCommand>, 2> commands{};
  SlaveState last_state;
  bool have_state = false;
  ForceCommand first;
  bool have_first = false;
};

TEST(SiteNoAllocTest, BothEndsTickWithoutAllocatingForEveryController) {
  if (!AllocationCounter::available()) {
    GTEST_SKIP() << "allocation hooks are off under a sanitizer (it owns malloc)";
  }
  for (const std::string& layer : link_layers().names()) {
    Scenario scenario;
    scenario.passivity.method = layer;
    for (const std::string& name : controller_registry().names()) {
      SCOPED_TRACE(name + " with passivity " + layer);
      Loop loop(scenario, name);
      std::int64_t k = 0;
      for (; k < 200; ++k) loop.tick(k);
      std::int64_t allocations = 0;
      {
        AllocationCounter counter;
        for (; k < 2200; ++k) loop.tick(k);
        allocations = counter.count();
      }
      EXPECT_EQ(allocations, 0) << name;
      // The counted ticks went through a hold and back.
      EXPECT_GT(loop.slave.validator().rejected(RejectReason::kOldOrDuplicateSeq), 0u) << name;
      EXPECT_EQ(loop.slave_events.holds, 1) << name;
      EXPECT_EQ(loop.slave.last().state.status, SlaveStatus::kActive) << name;
    }
  }
}

}  // namespace
}  // namespace ffteleop
