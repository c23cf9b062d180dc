// The typed scenario: every parameter of docs/model.md §1–7, with the reference
// configuration ("paper") as the default values. Plain data, no protobuf: the
// protobuf text format is an edge (scenario_io.hpp) that fills this struct.
#pragma once

#include <array>
#include <string>

namespace ffteleop {

// Robot (paper eq. 1): M ẍ = −Dr ẋ − F_env + Fc.
struct PlantParams {
  double mass_kg = 0.5;
  double damping_n_s_per_m = 0.1;
  double initial_position_m = 0.0;
  double initial_velocity_mps = 0.0;
};

// Tissue, puncture and wall (docs/model.md §1, §7 #1–2).
struct EnvironmentParams {
  double tissue_depth_m = 0.0075;  // puncture: contact lost at this depth
  // K_t(x) = base + quadratic·(x / tissue_depth)², docs/model.md §7 #1.
  double tissue_stiffness_base_n_per_m = 0.05;
  double tissue_stiffness_quadratic_n_per_m = 0.20;
  double tissue_damping_n_s_per_m = 0.5;
  double wall_position_m = 0.015;
  double wall_stiffness_n_per_m = 150.0;  // acts on the penetration x − wall
  double wall_damping_n_s_per_m = 0.0;    // 0: purely elastic collision
};

// Human operator (docs/model.md §2, §7 #4): Fh = lag/(s+lag)·(kp·e_v + ki∫e_v).
struct OperatorParams {
  double desired_velocity_mps = 0.001;
  double proportional_gain_n_s_per_m = 1.0;
  double integral_gain_n_per_m = 2.0;
  double lag_rad_per_s = 25.0;
  double push_force_n = 0.005;        // eq. 30, after perceived contact
  double contact_position_m = 0.015;  // received x at which PUSH latches
};

// The outer loop's transport delay when no impairment spec is given (§7 #3).
struct LinkParams {
  double forward_delay_s = 0.1;   // master → slave (command)
  double backward_delay_s = 0.1;  // slave → master (state)
};

// Time-domain passivity (docs/passivity.md, "TDPA"): a passivity observer and
// controller at each port of the channel.
struct TdpaParams {
  // The controllers act only above these flows and efforts (a floor that
  // weakens the guarantee: docs/passivity.md, "Where the guarantee is weakened").
  double min_flow_mps = 0.0;
  double min_effort_n = 0.0;
  // Caps on one step's correction: the slave's effort change |α·ẋ| (an
  // actuator's share) and the master's displayed-flow change |β·Fh|.
  double max_effort_correction_n = 1.0;
  double max_flow_correction_mps = 0.01;
};

enum class WaveGuard { kEnergy, kNone };

// Wave variables (docs/passivity.md, "Wave variables"): u = (F + b·ẋ)/√(2b).
struct WaveParams {
  double impedance_n_s_per_m = 0.3;  // b
  // First-order low-pass of the received wave; 0: none. Without one, reflections
  // between the terminations (docs/passivity.md, "Wave variables") ring at the
  // sample rate.
  double filter_cutoff_hz = 2.0;
  // kEnergy: a receiver never puts out more wave energy than the sender put
  // in (holding a wave over loss or jitter would); kNone: the plain transform.
  WaveGuard guard = WaveGuard::kEnergy;
};

struct PassivityParams {
  // The link layer between each end and its channel, from the registry in
  // common/core/link/link_layers.hpp: "none" (the paper), "tdpa", "wave".
  std::string method = "none";
  TdpaParams tdpa;
  WaveParams wave;
};

// The master end's extensions (common/core/master/master_controller.hpp).
struct MasterParams {
  std::string controller = "none";  // a registered master controller
};

enum class CommandFilterMode { kFiltered, kExact };

// Slave-side command filter producing Fd, Ḟd, F̈d (docs/model.md §7 #5).
struct CommandFilterParams {
  CommandFilterMode mode = CommandFilterMode::kFiltered;
  double natural_frequency_rad_per_s = 5.0;
  double damping_ratio = 4.0;
};

// One input of an RBF lattice: `count` centres evenly spaced on [min, max],
// width equal to the spacing (docs/model.md §6).
struct RbfAxisParams {
  double min = 0.0;
  double max = 1.0;
  int count = 3;
};

struct RbfLatticeParams {
  std::array<RbfAxisParams, 3> axes;
};

// Direct force (baseline A, eq. 3).
struct DirectForceParams {
  double force_scale = 1.0;  // Ks
};

// Backstepping, with and without tuning functions (eqs. 17–29, docs/model.md §4–5).
struct BacksteppingParams {
  double force_scale = 3.0;  // Ks
  double lambda = 1.0;       // Λ, in (m/s)/N
  double g1 = 2.0;
  double g2 = 4.0;
  double beta_eps = 0.1;
  double beta_p = 0.1;
  double beta_alpha = 0.1;
  double nu_eps = 0.1;
  double nu_alpha = 0.1;
  double p_hat_initial = 2.0;
  double p_min = 1.0;
  double p_max = 5.0;
  // φε(x, Fd, s): x [m], Fd [N], s [m/s].
  RbfLatticeParams rbf_eps{{{{0.0, 0.015, 7}, {0.0, 0.020, 3}, {-0.002, 0.002, 3}}}};
  // φα(x, ẋ, Fc): x [m], ẋ [m/s], Fc [N].
  RbfLatticeParams rbf_alpha{{{{0.0, 0.015, 7}, {-0.002, 0.004, 3}, {0.0, 0.020, 3}}}};
};

// Actuator limits applied to every controller's output (docs/model.md §7 #9).
struct ActuatorParams {
  double max_abs_force_n = 1.0;
  double max_abs_force_rate_nps = 10.0;
};

// The live slave's safe hold (ACTIVE → SAFE_HOLD → ACTIVE) and command checks.
// Live, and offline unless idealized (the Simulator runs the same SlaveSite,
// common/core/site/slave_site.hpp).
struct SafetyParams {
  // Our freshness watchdog: no accepted command for this long → SAFE_HOLD. Fast
  // DDS counts a deadline only after a first sample and fires ~1 ms early.
  double command_timeout_s = 0.02;
  // DDS requested-deadline misses in a row (no accepted command between) → SAFE_HOLD.
  int deadline_misses_to_hold = 2;
  double hold_ramp_s = 0.5;    // the applied command ramps to zero over this time
  double resume_ramp_s = 0.2;  // ... and back to full after resuming
  int fresh_commands_to_resume = 20;
  // ... arriving with no gap longer than this between two of them.
  double resume_max_gap_s = 0.005;
  // On activation the applied command steps by at most this much; a larger
  // step is ramped over resume_ramp_s. A paper run activates at Fh ≈ 0.4 mN.
  double max_activation_step_n = 0.001;
  // Larger commands are rejected as out of range. The derivative bounds keep
  // the controller's products finite; the paper's operator peaks at 0.12 N/s
  // and 2.9 N/s² (docs/reliability.md, "Bounded commands").
  double max_abs_operator_force_n = 1.0;
  double max_abs_operator_force_rate_nps = 100.0;
  double max_abs_operator_force_accel_nps2 = 10000.0;
  // Older sender stamps are rejected; 0: no check (clocks may differ). With
  // the check on, stamps more than max_clock_skew_s in the future are too.
  double max_command_age_s = 0.0;
  double max_clock_skew_s = 0.01;
};

struct SimulationParams {
  double duration_s = 60.0;
  double step_s = 0.001;  // RK4 step (docs/model.md §7 #10), also the live loops' period
};

struct Scenario {
  std::string name = "paper";
  SimulationParams simulation;
  PlantParams plant;
  EnvironmentParams environment;
  OperatorParams operator_model;
  LinkParams link;
  PassivityParams passivity;
  MasterParams master;
  CommandFilterParams command_filter;
  DirectForceParams direct;
  BacksteppingParams backstepping;
  ActuatorParams actuator;
  SafetyParams safety;
};

}  // namespace ffteleop
