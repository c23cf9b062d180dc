// The lockstep offline simulator: operator (master) ↔ channels ↔ slave, in
// virtual time, deterministic. Each tick the master reads the newest state it
// has received, latches its phase, sends a command and integrates its filter;
// the slave reads the newest command, publishes its state and steps by RK4.
// The live executables run the same two halves on two clocks.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "common/core/control/controller.hpp"
#include "common/core/metrics/metrics.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/channel.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {

// One row of the slave's trajectory, what --trace writes.
struct TraceRow {
  double t_s = 0.0;
  SlaveOutput slave;
  ForceCommand applied_command;    // as received by the slave (delayed)
  OperatorOutput operator_output;  // as produced on the master at t
  // The controller's declared diagnostics (on_start()'s specs), valid during on_row().
  std::span<const double> diagnostics;
};

class TraceObserver {
 public:
  virtual ~TraceObserver() = default;
  // Before the first row: the diagnostics each row will carry.
  virtual void on_start(std::span<const DiagnosticSpec> /*diagnostics*/) {}
  virtual void on_row(const TraceRow& row) = 0;
};

struct SimulationLinks {
  std::unique_ptr<Channel<ForceCommand>> forward;  // master → slave
  std::unique_ptr<Channel<SlaveState>> backward;   // slave → master
};

// Constant delays from scenario.link.
SimulationLinks constant_delay_links(const Scenario& scenario);

struct SimulationResult {
  std::string controller;  // its registry name
  Metrics metrics;
  std::int64_t steps = 0;
};

class Simulator {
 public:
  // `controller`: a name in the controller registry (std::invalid_argument otherwise).
  Simulator(const Scenario& scenario, std::string controller, SimulationLinks links);
  explicit Simulator(const Scenario& scenario, std::string controller)
      : Simulator(scenario, std::move(controller), constant_delay_links(scenario)) {}

  // Runs the whole scenario; stops early if the state becomes non-finite.
  SimulationResult run(TraceObserver* observer = nullptr);

 private:
  Scenario scenario_;
  std::string controller_;
  SimulationLinks links_;
};

// Step of the scenario in integer nanoseconds (virtual time is exact).
std::int64_t step_ns(const Scenario& scenario);
std::int64_t seconds_to_ns(double seconds);

}  // namespace ffteleop
