// The lockstep offline simulator: operator (master) ↔ channels ↔ slave, in
// virtual time, deterministic. Each tick the master end (MasterSite: state
// validation, link port, master controller, operator source) reads what the
// backward channel delivered and sends a command; the slave end (SlaveSite:
// command validation, link port, safety supervisor, FAULT handling) reads
// what the forward channel delivered, publishes its state and steps by RK4.
// The live executables run the same two sites on two clocks; here monotonic
// = wall = virtual time, writers never lose liveliness, and the DDS command
// deadline is counted on virtual time (kCommandDeadlineNs).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "common/core/control/controller.hpp"
#include "common/core/link/link_port.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/metrics/metrics.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/model/operator_source.hpp"
#include "common/core/model/samples.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/channel.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {

// One row of the slave's trajectory, what --trace writes.
struct TraceRow {
  double t_s = 0.0;
  SlaveOutput slave;
  ForceCommand applied_command;    // received (delayed) × hold factor
  OperatorOutput operator_output;  // as produced on the master at t
  // The controller's declared diagnostics (on_start()'s specs), valid during on_row().
  std::span<const double> diagnostics;
  // The passivity layer (docs/passivity.md); NaN where not known (a
  // recording that does not hold them).
  double displayed_velocity_mps = std::numeric_limits<double>::quiet_NaN();  // ẋ_m
  double hand_position_m = std::numeric_limits<double>::quiet_NaN();         // x_m = ∫ẋ_m
  double master_observed_j = std::numeric_limits<double>::quiet_NaN();       // W at the master
  double slave_observed_j = std::numeric_limits<double>::quiet_NaN();        // W at the slave
  double dissipated_j = std::numeric_limits<double>::quiet_NaN();            // both ports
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

// The DDS requested deadline of the command reader (deploy/dds/
// ffteleop_profiles.xml, docs/reliability.md "Safe hold"), counted offline
// as Fast DDS does: after the first sample, one miss per period without one.
inline constexpr std::int64_t kCommandDeadlineNs = 10'000'000;

// What the safety path did in a run (idealized: everything accepted, no hold).
// A run stops at FAULT (the state diverged), so there is no time in FAULT.
struct SafetyCounts {
  bool idealized = false;
  // Commands and states by verdict, indexed by RejectReason (0: accepted).
  std::array<std::uint64_t, kRejectReasonCount> commands{};
  std::array<std::uint64_t, kRejectReasonCount> states{};
  double safe_hold_s = 0.0;  // time the slave reported SAFE_HOLD (as the live analysis counts)
  std::uint64_t safe_hold_entries = 0;  // ACTIVE → SAFE_HOLD transitions
  std::uint64_t deadline_misses = 0;    // emulated DDS deadline misses on commands
};

struct SimulationResult {
  std::string controller;  // its registry name
  Metrics metrics;
  std::int64_t steps = 0;
  SafetyCounts safety;
};

struct SimulatorOptions {
  // Bypass the slave's validator and supervisor and the master's validator:
  // every command applied in full as soon as it arrives (the simulator before
  // it ran the safety path).
  bool idealized = false;
  // Tests and tools: these hooks instead of the scenario's registered ones
  // (not owned; they must outlive run()).
  MasterController* master_controller = nullptr;
  MasterPort* master_port = nullptr;
  SlavePort* slave_port = nullptr;
  // The operator source instead of the scenario's operator model (a force
  // profile, docs/operator-sources.md); reset() at the start of every run().
  OperatorSource* operator_source = nullptr;
};

class Simulator {
 public:
  // `controller`: a name in the controller registry (std::invalid_argument otherwise).
  Simulator(const Scenario& scenario, std::string controller, SimulationLinks links,
            SimulatorOptions options = {});
  explicit Simulator(const Scenario& scenario, std::string controller,
                     SimulatorOptions options = {})
      : Simulator(scenario, std::move(controller), constant_delay_links(scenario), options) {}

  // Runs the whole scenario; stops early if the state becomes non-finite.
  SimulationResult run(TraceObserver* observer = nullptr);

 private:
  Scenario scenario_;
  std::string controller_;
  SimulationLinks links_;
  SimulatorOptions options_;
};

// Step of the scenario in integer nanoseconds (virtual time is exact).
std::int64_t step_ns(const Scenario& scenario);
std::int64_t seconds_to_ns(double seconds);

}  // namespace ffteleop
