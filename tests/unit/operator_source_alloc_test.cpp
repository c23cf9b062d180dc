// The operator sources allocate nothing per tick (docs/operator-sources.md):
// after construction, OperatorModelSource, ForceProfileSource (forward and
// after a jump back, which binary-searches) and ExternalDeviceSource (push,
// output, stale and fresh again, a device switch) make no heap allocation on
// the calling thread. Counted with replaced operator new and malloc
// (tests/support/alloc_counter); skipped under a sanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/model/external_device_source.hpp"
#include "common/core/model/force_profile_source.hpp"
#include "common/core/model/operator_model_source.hpp"
#include "tests/support/alloc_counter.hpp"

namespace ffteleop {
namespace {

using testing::AllocationCounter;

constexpr double kDt = 1e-3;

TEST(OperatorSourceAllocations, NoneWhileRunning) {
  if (!AllocationCounter::available()) GTEST_SKIP() << "no allocation counting under a sanitizer";
  const Scenario scenario;
  OperatorModelSource model(scenario.operator_model);
  std::vector<ForceProfileSample> samples(2000);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].t_s = 0.01 * static_cast<double>(i);
    samples[i].force_n = 0.002 * std::sin(samples[i].t_s);
  }
  ForceProfileSource profile(samples);
  ExternalDeviceSource device(scenario.safety, scenario.safety.command_timeout_s);
  OperatorForceSample s;
  s.device_id = 9;

  double sum = 0.0;
  std::int64_t counted = 0;
  {
    AllocationCounter counter;
    for (int k = 0; k < 30000; ++k) {
      const double t = k * kDt;
      const OperatorPerception seen{0.001 * t, 0.001, 0.0};
      sum += model.output(t, seen).force_n;
      model.step(t, seen, kDt);
      sum += profile.output(k == 15000 ? 1.0 : t, seen).force_dot_nps;  // one jump back
      profile.step(t, seen, kDt);
      // The device: 1 kHz, silent from 10 s to 10.1 s (stale, then fresh),
      // a new device_id from 20 s.
      if (k < 10000 || k >= 10100) {
        if (k == 20000) s.device_id = 10;
        ++s.seq;
        s.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
        s.force_n = 0.002 * std::sin(t);
        (void)device.push(s);
      }
      sum += device.output(t, seen).force_ddot_nps2;
      device.step(t, seen, kDt);
    }
    counted = counter.count();
  }
  EXPECT_EQ(counted, 0);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_GE(device.stale_transitions(), 1u);
  EXPECT_EQ(device.current_device(), 10u);
}

}  // namespace
}  // namespace ffteleop
