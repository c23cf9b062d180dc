// The operator sources (docs/operator-sources.md): the model adapter against
// OperatorModel bit for bit, the force profile's spline (exactness on cubics,
// tolerances on a sine at 1 kHz derived from the spline error bounds), the CSV
// reader's located errors, and the external device's validation, derivative
// estimate and stale timeout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "common/core/model/external_device_source.hpp"
#include "common/core/model/force_profile_source.hpp"
#include "common/core/model/operator_model_source.hpp"
#include "common/edge/config/force_profile_csv.hpp"
#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ---------------------------------------------------------------- the model

// A perception that runs through the paper's run: the slave moving at about
// v_des with some wobble, reaching the contact position (PUSH latches) and
// stopping at the wall; ticks with missed periods step several times.
OperatorPerception perceived(int k, double dt_s) {
  const double t = k * dt_s;
  const double x = std::min(0.001 * t + 1e-5 * std::sin(7.0 * t), 0.0162);
  const double v = x >= 0.0162 ? 0.0 : 0.001 + 7e-5 * std::cos(7.0 * t);
  const double a = x >= 0.0162 ? 0.0 : -4.9e-4 * std::sin(7.0 * t);
  return {x, v, a};
}

TEST(OperatorModelSource, EqualsOperatorModelBitForBitOverThePaperRun) {
  const Scenario scenario;  // the paper's parameters
  const double dt = scenario.simulation.step_s;
  const int ticks = static_cast<int>(std::llround(scenario.simulation.duration_s / dt));
  const OperatorModel model(scenario.operator_model);
  OperatorState state = model.initial_state();
  OperatorModelSource source(scenario.operator_model);
  bool pushed = false;
  for (int k = 0; k < ticks; ++k) {
    const OperatorPerception seen = perceived(k, dt);
    model.update_phase(state, seen);
    const OperatorOutput want = model.output(state, seen);
    const OperatorOutput got = source.output(k * dt, seen);
    ASSERT_TRUE(same_bits(want.force_n, got.force_n)) << k;
    ASSERT_TRUE(same_bits(want.force_dot_nps, got.force_dot_nps)) << k;
    ASSERT_TRUE(same_bits(want.force_ddot_nps2, got.force_ddot_nps2)) << k;
    ASSERT_EQ(want.phase, got.phase) << k;
    pushed = pushed || got.phase == OperatorPhase::kPush;
    const int steps = k % 997 == 0 ? 3 : 1;  // a missed period now and then
    for (int s = 0; s < steps; ++s) {
      model.step(state, seen, dt);
      source.step((k + s) * dt, seen, dt);
    }
  }
  EXPECT_TRUE(pushed);  // the run went through both phases
  source.reset();
  const OperatorOutput restarted = source.output(0.0, perceived(0, dt));
  EXPECT_EQ(restarted.force_n, 0.0);
  EXPECT_EQ(restarted.phase, OperatorPhase::kMove);
}

// -------------------------------------------------------------- the profile

std::vector<ForceProfileSample> sampled(double t0, double t1, std::size_t n, auto f) {
  std::vector<ForceProfileSample> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s[i].t_s = t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n - 1);
    s[i].force_n = f(s[i].t_s);
  }
  return s;
}

TEST(ForceProfileSource, NotAKnotReproducesACubicExactly) {
  // f = 0.2 - 0.3 t + 0.5 t² - 0.25 t³ on uneven samples. The cubic meets
  // every not-a-knot condition and the spline is unique, so the spline is
  // the cubic: the differences are rounding only. Tolerance: the solve's and
  // the evaluation's rounding, a few hundred ulps of the values' scale (1).
  auto f = [](double t) { return 0.2 - 0.3 * t + 0.5 * t * t - 0.25 * t * t * t; };
  auto df = [](double t) { return -0.3 + 1.0 * t - 0.75 * t * t; };
  auto ddf = [](double t) { return 1.0 - 1.5 * t; };
  std::vector<ForceProfileSample> s;
  for (double t : {0.0, 0.1, 0.35, 0.4, 0.8, 1.3, 1.31, 2.0}) s.push_back({t, f(t)});
  ForceProfileSource p(s, SplineEnd::kNotAKnot);
  for (double t = 0.0; t < 2.0; t += 0.0137) {
    const OperatorOutput o = p.output(t, {});
    EXPECT_NEAR(o.force_n, f(t), 1e-13) << t;
    EXPECT_NEAR(o.force_dot_nps, df(t), 1e-12) << t;
    EXPECT_NEAR(o.force_ddot_nps2, ddf(t), 1e-11) << t;
  }
}

TEST(ForceProfileSource, ClampedReproducesACubicWithFlatEndsExactly) {
  // smoothstep 0.4 (3u² - 2u³) on [0, 1]: zero slope at both ends, so the
  // default end condition (Ḟh = 0 at the ends) holds for it exactly.
  auto f = [](double t) { return 0.4 * (3 * t * t - 2 * t * t * t); };
  auto df = [](double t) { return 0.4 * (6 * t - 6 * t * t); };
  auto ddf = [](double t) { return 0.4 * (6 - 12 * t); };
  const auto s = sampled(0.0, 1.0, 11, f);
  ForceProfileSource p(s);
  for (double t = 0.0; t < 1.0; t += 0.001) {
    const OperatorOutput o = p.output(t, {});
    ASSERT_NEAR(o.force_n, f(t), 1e-14) << t;
    ASSERT_NEAR(o.force_dot_nps, df(t), 1e-13) << t;
    ASSERT_NEAR(o.force_ddot_nps2, ddf(t), 1e-12) << t;
  }
  EXPECT_NEAR(p.peaks().force_n, 0.4, 1e-15);
  EXPECT_NEAR(p.peaks().force_dot_nps, 0.6, 1e-13);  // at t = 0.5
  EXPECT_NEAR(p.peaks().force_ddot_nps2, 2.4, 1e-12);
  EXPECT_EQ(p.peaks().sample_force_n, 0.4);
}

TEST(ForceProfileSource, PeaksShowTheOvershootOfSparseCorners) {
  // A ramp then a plateau in three samples: the C² spline overshoots the
  // plateau (the price of continuous F̈h; docs/operator-sources.md).
  ForceProfileSource p(std::vector<ForceProfileSample>{{0.0, 0.0}, {1.0, 0.002}, {5.0, 0.002}});
  EXPECT_EQ(p.peaks().sample_force_n, 0.002);
  EXPECT_GT(p.peaks().force_n, 0.003);
  double seen = 0.0;
  for (double t = 0.0; t < 5.0; t += 0.001) seen = std::max(seen, p.output(t, {}).force_n);
  EXPECT_NEAR(seen, p.peaks().force_n, 1e-9);  // the peak is the spline's, found exactly
}

TEST(ForceProfileSource, SineAt1kHzWithinTheSplineErrorBounds) {
  // Fh = A sin(ωt), A = 0.5 N, 2 Hz, sampled every h = 1 ms over 3 s. Away
  // from the ends (whose clamped slope is wrong for a sine; the error decays
  // by 2 - √3 ≈ 0.27 per sample, below rounding after 30), the classical
  // bounds for cubic spline interpolation (Hall and Meyer 1976) hold:
  //   |f - s| <= 5/384 h⁴ |f⁗|, |f' - s'| <= 1/24 h³ |f⁗|, |f'' - s''| <= 3/8 h² |f⁗|
  // with |f⁗| = A ω⁴ = 1.25e4 N/s⁴: 1.6e-10 N, 5.2e-7 N/s, 4.7e-3 N/s².
  const double A = 0.5, w = 2 * std::numbers::pi * 2.0, h = 1e-3;
  const double f4 = A * w * w * w * w;
  const auto s = sampled(0.0, 3.0, 3001, [&](double t) { return A * std::sin(w * t); });
  ForceProfileSource p(s);
  double e0 = 0, e1 = 0, e2 = 0;
  for (double t = 0.05; t < 2.95; t += 0.0001) {
    const OperatorOutput o = p.output(t, {});
    e0 = std::max(e0, std::abs(o.force_n - A * std::sin(w * t)));
    e1 = std::max(e1, std::abs(o.force_dot_nps - A * w * std::cos(w * t)));
    e2 = std::max(e2, std::abs(o.force_ddot_nps2 + A * w * w * std::sin(w * t)));
  }
  EXPECT_LE(e0, 5.0 / 384.0 * h * h * h * h * f4);
  EXPECT_LE(e1, 1.0 / 24.0 * h * h * h * f4);
  EXPECT_LE(e2, 3.0 / 8.0 * h * h * f4);
  std::cout << "sine 2 Hz at 1 kHz: max error Fh " << e0 << " N, dFh " << e1 << " N/s, d2Fh " << e2
            << " N/s2 (bounds " << 5.0 / 384.0 * h * h * h * h * f4 << ", "
            << 1.0 / 24.0 * h * h * h * f4 << ", " << 3.0 / 8.0 * h * h * f4 << ")\n";
}

TEST(ForceProfileSource, HoldsTheEndsAndIsContinuousAcrossThem) {
  std::vector<ForceProfileSample> s{{0.5, 0.1}, {1.0, 0.3}, {1.5, 0.2}, {2.0, 0.25}};
  ForceProfileSource p(s);
  const OperatorOutput before = p.output(0.0, {});
  EXPECT_EQ(before.force_n, 0.1);
  EXPECT_EQ(before.force_dot_nps, 0.0);
  EXPECT_EQ(before.force_ddot_nps2, 0.0);
  const OperatorOutput after = p.output(5.0, {});
  EXPECT_EQ(after.force_n, 0.25);
  EXPECT_EQ(after.force_dot_nps, 0.0);
  EXPECT_EQ(after.force_ddot_nps2, 0.0);
  // Fh and Ḟh continuous at the ends (clamped), and at the samples.
  for (double t : {0.5, 1.0, 1.5, 2.0}) {
    const OperatorOutput l = p.at(std::nextafter(t, 0.0));
    const OperatorOutput r = p.at(t);
    EXPECT_NEAR(l.force_n, r.force_n, 1e-12) << t;
    EXPECT_NEAR(l.force_dot_nps, r.force_dot_nps, 1e-9) << t;
    if (t > 0.5 && t < 2.0) {
      EXPECT_NEAR(l.force_ddot_nps2, r.force_ddot_nps2, 1e-9) << t;
    }
  }
  // output() after jumping back and forth equals at() (the cursor is a hint only).
  for (double t : {1.7, 0.6, 1.99, 0.5, 1.0, 1.2}) {
    const OperatorOutput a = p.output(t, {});
    const OperatorOutput b = p.at(t);
    EXPECT_TRUE(same_bits(a.force_n, b.force_n) && same_bits(a.force_dot_nps, b.force_dot_nps) &&
                same_bits(a.force_ddot_nps2, b.force_ddot_nps2))
        << t;
  }
}

TEST(ForceProfileSource, PhaseColumnAndSmallProfiles) {
  std::vector<ForceProfileSample> s{
      {0.0, 0.0, OperatorPhase::kMove}, {1.0, 0.1, OperatorPhase::kPush}, {2.0, 0.1}};
  ForceProfileSource p(s);
  EXPECT_EQ(p.output(-1.0, {}).phase, OperatorPhase::kMove);
  EXPECT_EQ(p.output(0.99, {}).phase, OperatorPhase::kMove);
  EXPECT_EQ(p.output(1.0, {}).phase, OperatorPhase::kPush);
  EXPECT_EQ(p.output(3.0, {}).phase, OperatorPhase::kMove);
  ForceProfileSource one(std::vector<ForceProfileSample>{{0.2, 0.05}});
  EXPECT_EQ(one.output(0.0, {}).force_n, 0.05);
  EXPECT_EQ(one.output(9.0, {}).force_n, 0.05);
  for (SplineEnd end : {SplineEnd::kClampedZero, SplineEnd::kNatural, SplineEnd::kNotAKnot}) {
    ForceProfileSource two(std::vector<ForceProfileSample>{{0.0, 0.0}, {1.0, 1.0}}, end);
    EXPECT_NEAR(two.output(0.5, {}).force_n, 0.5, 1e-15);
    ForceProfileSource three(std::vector<ForceProfileSample>{{0.0, 0.0}, {1.0, 1.0}, {2.0, 4.0}},
                             end);
    if (end == SplineEnd::kNotAKnot) {  // the parabola t²
      EXPECT_NEAR(three.output(1.5, {}).force_n, 2.25, 1e-14);
      EXPECT_NEAR(three.output(1.5, {}).force_ddot_nps2, 2.0, 1e-14);
    }
    EXPECT_NEAR(three.output(1.0, {}).force_n, 1.0, 1e-15);
  }
}

TEST(ForceProfileSource, RefusesBadSamples) {
  EXPECT_THROW(ForceProfileSource(std::vector<ForceProfileSample>{}), std::invalid_argument);
  EXPECT_THROW(ForceProfileSource(std::vector<ForceProfileSample>{{0.0, 0.0}, {0.0, 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(ForceProfileSource(std::vector<ForceProfileSample>{{0.0, NAN}}),
               std::invalid_argument);
}

// ------------------------------------------------------------------ the CSV

class ForceProfileCsv : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (std::filesystem::path(::testing::TempDir()) / name).string();
    std::ofstream(p) << text;
    return p;
  }
  // The ConfigError's message, or "" if the file was read.
  std::string error_of(const std::string& name, const std::string& text) {
    const std::string p = write(name, text);
    try {
      read_force_profile_csv(p);
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(p + ":", 0), 0u) << m;  // starts with the file
      return m.substr(p.size());
    }
    return "";
  }
};

TEST_F(ForceProfileCsv, ReadsHeaderCommentsAndPhase) {
  const std::string p = write("ok.csv",
                              "# a profile\n\n"
                              "force_n, t_s ,phase\n"
                              "0.0,0.0,MOVE\n"
                              "  # mid comment\n"
                              "0.125,0.5,push\r\n"
                              "-0.25,1.5,Move\n");
  const std::vector<ForceProfileSample> s = read_force_profile_csv(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[1].t_s, 0.5);
  EXPECT_EQ(s[1].force_n, 0.125);
  EXPECT_EQ(s[1].phase, OperatorPhase::kPush);
  EXPECT_EQ(s[2].force_n, -0.25);
  EXPECT_EQ(s[2].phase, OperatorPhase::kMove);
  const std::vector<ForceProfileSample> two =
      read_force_profile_csv(write("two.csv", "t_s,force_n\n0,0\n1e-3,1e-4\n"));
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].phase, OperatorPhase::kMove);
  const std::vector<ForceProfileSample> bom =
      read_force_profile_csv(write("bom.csv", "\xEF\xBB\xBFt_s,force_n\n0,0.5\n"));
  ASSERT_EQ(bom.size(), 1u);
  EXPECT_EQ(bom[0].force_n, 0.5);
}

TEST_F(ForceProfileCsv, ErrorsAreLocated) {
  EXPECT_EQ(error_of("empty.csv", ""),
            ":1:1: empty force profile: no header (t_s,force_n[,phase]) and no rows");
  EXPECT_EQ(error_of("comments.csv", "# only\n\n"),
            ":3:1: empty force profile: no header (t_s,force_n[,phase]) and no rows");
  EXPECT_EQ(error_of("norows.csv", "t_s,force_n\n"),
            ":2:1: no data rows after the header (at least one is needed)");
  EXPECT_EQ(error_of("missing.csv", "t_s\n0\n"),
            ":1:1: header: missing column 'force_n' (the header is t_s,force_n with an optional "
            "phase column)");
  EXPECT_EQ(error_of("unknown.csv", "t_s,force_n,fx\n"),
            ":1:13: header column 'fx': unknown (allowed: t_s, force_n and optionally phase)");
  EXPECT_EQ(error_of("twice.csv", "t_s,force_n,t_s\n"), ":1:13: header column 't_s' appears twice");
  EXPECT_EQ(error_of("nan.csv", "t_s,force_n\n0,0\n0.001, nan\n"),
            ":3:8: column force_n = 'nan': not finite (a finite decimal is allowed)");
  EXPECT_EQ(error_of("inf.csv", "t_s,force_n\ninf,0\n"),
            ":2:1: column t_s = 'inf': not finite (a finite decimal is allowed)");
  EXPECT_EQ(error_of("huge.csv", "t_s,force_n\n0,1e999\n"),
            ":2:3: column force_n = '1e999': not finite (a finite decimal is allowed)");
  EXPECT_EQ(error_of("text.csv", "t_s,force_n\n0,0.1N\n"),
            ":2:3: column force_n = '0.1N': not a number (a finite decimal)");
  EXPECT_EQ(error_of("blank.csv", "t_s,force_n\n0,\n"),
            ":2:3: column force_n = '': not a number (a finite decimal)");
  EXPECT_EQ(error_of("order.csv", "t_s,force_n\n0,0\n# c\n0.002,0\n0.002,0\n"),
            ":5:1: column t_s = '0.002': not after line 4's t_s (t must increase strictly)");
  EXPECT_EQ(error_of("fields.csv", "t_s,force_n\n0,0,0\n"), ":2:5: 3 fields, the header has 2");
  EXPECT_EQ(error_of("few.csv", "t_s,force_n\n0\n"), ":2:2: 1 fields, the header has 2");
  EXPECT_EQ(error_of("phase.csv", "t_s,force_n,phase\n0,0,HOLD\n"),
            ":2:5: column phase = 'HOLD': allowed are MOVE and PUSH");
  EXPECT_EQ(error_of("long.csv", "t_s,force_n\n" + std::string(5000, '1') + "\n"),
            ":2:4097: line longer than 4096 characters (a CSV of t_s,force_n[,phase] is allowed)");
  const std::string missing = (std::filesystem::path(::testing::TempDir()) / "nope.csv").string();
  EXPECT_THROW(read_force_profile_csv(missing), ConfigError);
}

// --------------------------------------------------------- the device source

OperatorForceSample device_sample(std::uint64_t seq, double t_s, double f) {
  OperatorForceSample s;
  s.device_id = 42;
  s.seq = seq;
  s.stamp_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  s.force_n = f;
  return s;
}

TEST(ExternalDeviceSource, NewestSampleThenZeroWhenStale) {
  const SafetyParams safety;
  ExternalDeviceSource d(safety, 0.02);
  EXPECT_EQ(d.output(0.0, {}).force_n, 0.0);  // nothing yet: zero, stale
  EXPECT_TRUE(d.stale());
  OperatorForceSample s = device_sample(1, 0.0, 0.3);
  s.has_derivatives = true;
  s.force_dot_nps = 0.5;
  s.force_ddot_nps2 = -2.0;
  ASSERT_EQ(d.push(s), RejectReason::kNone);  // received at the next output()'s time
  OperatorOutput o = d.output(0.001, {});
  EXPECT_FALSE(d.stale());
  EXPECT_EQ(o.force_n, 0.3);
  EXPECT_EQ(o.force_dot_nps, 0.5);
  EXPECT_EQ(o.force_ddot_nps2, -2.0);
  EXPECT_EQ(d.output(0.021, {}).force_n, 0.3);  // 20 ms old: still fresh
  o = d.output(0.0215, {});                     // past the timeout: zero
  EXPECT_TRUE(d.stale());
  EXPECT_EQ(o.force_n, 0.0);
  EXPECT_EQ(o.force_dot_nps, 0.0);
  EXPECT_EQ(o.force_ddot_nps2, 0.0);
  EXPECT_EQ(d.stale_transitions(), 1u);
  // The device comes back: its next sample is used at once.
  s.seq = 2;
  s.stamp_ns += 50'000'000;
  s.force_n = 0.1;
  ASSERT_EQ(d.push(s), RejectReason::kNone);
  EXPECT_EQ(d.output(0.05, {}).force_n, 0.1);
  EXPECT_FALSE(d.stale());
  d.reset();
  EXPECT_EQ(d.output(0.05, {}).force_n, 0.0);
  EXPECT_FALSE(d.ever_received());
}

TEST(ExternalDeviceSource, ValidatesLikeTheOtherStreams) {
  SafetyParams safety;
  ExternalDeviceSource d(safety, 0.02);
  d.output(0.0, {});
  EXPECT_EQ(d.push(device_sample(1, 0.0, NAN)), RejectReason::kNonFinite);
  EXPECT_EQ(d.push(device_sample(1, 0.0, 1.5)), RejectReason::kOutOfRange);
  OperatorForceSample fast = device_sample(1, 0.0, 0.1);
  fast.has_derivatives = true;
  fast.force_dot_nps = 1e3;
  EXPECT_EQ(d.push(fast), RejectReason::kOutOfRange);
  fast.force_dot_nps = INFINITY;
  EXPECT_EQ(d.push(fast), RejectReason::kNonFinite);
  OperatorForceSample anonymous = device_sample(1, 0.0, 0.1);
  anonymous.device_id = 0;
  EXPECT_EQ(d.push(anonymous), RejectReason::kOutOfRange);
  EXPECT_EQ(d.push(device_sample(0, 0.0, 0.1)), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(d.output(0.001, {}).force_n, 0.0);  // nothing accepted: still zero
  ASSERT_EQ(d.push(device_sample(5, 0.001, 0.1)), RejectReason::kNone);
  EXPECT_EQ(d.output(0.002, {}).force_n, 0.1);
  EXPECT_EQ(d.push(device_sample(5, 0.002, 0.2)), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(d.push(device_sample(4, 0.002, 0.2)), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(d.push(device_sample(6, 0.001, 0.2)), RejectReason::kStaleStamp);
  OperatorForceSample other = device_sample(1, 0.002, 0.2);
  other.device_id = 7;
  EXPECT_EQ(d.push(other), RejectReason::kOtherStream);  // device 42 is fresh
  EXPECT_EQ(d.output(0.003, {}).force_n, 0.1);           // ... and still the one used
  EXPECT_EQ(d.output(0.030, {}).force_n, 0.0);           // 42 went silent: zero
  EXPECT_EQ(d.push(other), RejectReason::kNone);         // ... and 7 may take over
  EXPECT_EQ(d.output(0.031, {}).force_n, 0.2);
  EXPECT_EQ(d.current_device(), 7u);
  EXPECT_EQ(d.rejected(RejectReason::kOldOrDuplicateSeq), 3u);
  EXPECT_EQ(d.rejected(RejectReason::kOutOfRange), 3u);
  EXPECT_EQ(d.rejected(RejectReason::kNonFinite), 2u);
  EXPECT_EQ(d.rejected(RejectReason::kStaleStamp), 1u);
  EXPECT_EQ(d.rejected(RejectReason::kOtherStream), 1u);
  EXPECT_THROW(ExternalDeviceSource(safety, 0.0), std::invalid_argument);
  EXPECT_THROW(ExternalDeviceSource(safety, 0.02, 2), std::invalid_argument);
}

TEST(ExternalDeviceSource, DerivativesExactOnAQuadratic) {
  // Least squares on a quadratic is the quadratic: exact but for rounding,
  // whatever the (irregular) sampling.
  auto f = [](double t) { return 0.1 + 0.2 * t - 0.8 * t * t; };
  ExternalDeviceSource d(SafetyParams{}, 0.02);
  double t = 0.0;
  for (std::uint64_t k = 1; k <= 40; ++k) {
    t += k % 3 == 0 ? 0.0013 : 0.0009;
    ASSERT_EQ(d.push(device_sample(k, t, f(t))), RejectReason::kNone);
    d.output(t, {});
  }
  const OperatorOutput o = d.output(t, {});
  EXPECT_EQ(o.force_n, f(t));
  EXPECT_NEAR(o.force_dot_nps, 0.2 - 1.6 * t, 1e-9);
  EXPECT_NEAR(o.force_ddot_nps2, -1.6, 1e-5);
}

TEST(ExternalDeviceSource, DerivativesOnASineAt1kHz) {
  // Fh = A sin(ωt), A = 0.2 N, 1 Hz, at 1 kHz, window 16 samples (span
  // L = 15 ms). The endpoint quadratic fit is exact on quadratics, so its
  // error is led by the cubic term f'''/6 τ³: fitting u³ on 16 even points of
  // [-1, 0] gives slope -0.581 and curvature -3.0 at u = 0 (exactly -3/5 and
  // -3 in the continuous limit), so
  //   |Ḟh error| ≈ 0.0968 |f'''| L²,  |F̈h error| ≈ 0.5 |f'''| L,
  // with |f'''| = A ω³ = 49.6 N/s³: 1.08e-3 N/s and 0.372 N/s² (amplitudes
  // 1.26 N/s and 7.9 N/s²). Tolerance: those leading terms + 10 % for the
  // higher-order terms (f⁗ L relative to f''': 2 %).
  const double A = 0.2, w = 2 * std::numbers::pi, L = 0.015;
  const double f3 = A * w * w * w;
  ExternalDeviceSource d(SafetyParams{}, 0.02, 16);
  double e1 = 0, e2 = 0;
  for (std::uint64_t k = 1; k <= 3000; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    ASSERT_EQ(d.push(device_sample(k, t, A * std::sin(w * t))), RejectReason::kNone);
    const OperatorOutput o = d.output(t, {});
    if (k < 16) continue;  // window not full yet
    e1 = std::max(e1, std::abs(o.force_dot_nps - A * w * std::cos(w * t)));
    e2 = std::max(e2, std::abs(o.force_ddot_nps2 + A * w * w * std::sin(w * t)));
  }
  const double b1 = 1.1 * 0.0968 * f3 * L * L, b2 = 1.1 * 0.5 * f3 * L;
  EXPECT_LE(e1, b1);
  EXPECT_LE(e2, b2);
  EXPECT_GE(e2, 0.5 * b2);  // the lag is real: the estimate is not the exact value
  std::cout << "device sine 1 Hz at 1 kHz, window 16: max error dFh " << e1 << " N/s, d2Fh " << e2
            << " N/s2 (tolerances " << b1 << ", " << b2 << ")\n";
}

TEST(ExternalDeviceSource, EstimatedDerivativesAreSaturatedToTheLimits) {
  SafetyParams safety;
  safety.max_abs_operator_force_rate_nps = 1.0;
  ExternalDeviceSource d(safety, 0.02);
  ASSERT_EQ(d.push(device_sample(1, 0.000, 0.0)), RejectReason::kNone);
  ASSERT_EQ(d.push(device_sample(2, 0.001, 0.5)), RejectReason::kNone);  // 500 N/s
  EXPECT_EQ(d.output(0.001, {}).force_dot_nps, 1.0);
  EXPECT_EQ(d.saturated_derivatives(), 1u);
}

}  // namespace
}  // namespace ffteleop
