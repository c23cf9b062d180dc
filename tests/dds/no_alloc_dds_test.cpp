// No heap allocation on the 1 kHz path, DDS part (docs/realtime.md): after a
// warm-up, CommandReader::take and StateReader::take into a preallocated batch
// allocate nothing on the calling thread, nor do CommandWriter::write and
// StateWriter::write; status() neither; NetemStatsReader::take neither
// (NetemStatsWriter::write is only counted). A writer and a reader on two
// participants of this process, over the loopback UDP transport of the
// profiles (intra-process delivery is off). Fast DDS's own threads allocate
// as they like: only the calling thread is counted
// (tests/support/alloc_counter). No timing is asserted.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/support/alloc_counter.hpp"

namespace ffteleop::dds {
namespace {

using namespace std::chrono_literals;
using ffteleop::testing::AllocationCounter;
using testing::TestDomain;

constexpr int kWarmup = 100;
constexpr int kCounted = 500;

ParticipantOptions options_for(const TestDomain& domain, const char* name) {
  ParticipantOptions options;
  options.domain_id = domain.id();
  options.name = name;
  return options;
}

// Writes sample k and takes until it is there (or 2 s pass), counting the
// writes and the takes apart. Returns false if it never came.
template <typename Writer, typename Reader, typename Sample, std::size_t N>
bool round(Writer& writer, Reader& reader, const Sample& sample,
           std::array<Received<Sample>, N>& batch, std::int64_t& write_allocs,
           std::int64_t& take_allocs, bool count) {
  {
    AllocationCounter counter;
    writer.write(sample);
    if (count) write_allocs += counter.count();
  }
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  for (;;) {
    std::size_t n = 0;
    {
      AllocationCounter counter;
      n = reader.take(batch);
      (void)reader.status();
      if (count) take_allocs += counter.count();
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (batch[i].sample.seq == sample.seq) return true;
    }
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(200us);
  }
}

// `write_may_allocate`: only take() is held to zero; write()'s count is printed.
template <typename Writer, typename Reader, typename Sample>
void expect_no_alloc(Participant& a, Participant& b, bool write_may_allocate = false) {
  std::int64_t creation_allocs = 0;
  std::optional<Writer> made_writer;
  {
    AllocationCounter counter;
    made_writer.emplace(a);
    creation_allocs = counter.count();
  }
  // The hooks reach into libfastrtps: making an endpoint allocates there.
  EXPECT_GT(creation_allocs, 10);
  Writer& writer = *made_writer;
  Reader reader(b);
  ASSERT_TRUE(writer.wait_for_match(20s));
  ASSERT_TRUE(reader.wait_for_match(20s));
  std::array<Received<Sample>, 64> batch;  // preallocated, as in the loops
  std::int64_t write_allocs = 0;
  std::int64_t take_allocs = 0;
  int lost = 0;
  for (int k = 1; k <= kWarmup + kCounted; ++k) {
    Sample s;
    s.seq = static_cast<std::uint64_t>(k);
    s.stamp_ns = k * 1'000'000LL;
    s.stream_id = 9;
    if (!round(writer, reader, s, batch, write_allocs, take_allocs, k > kWarmup)) ++lost;
  }
  EXPECT_LT(lost, kCounted / 10) << "samples never arrived: the counts mean little";
  EXPECT_EQ(take_allocs, 0) << "allocations in " << kCounted << " take() polls' worth";
  if (write_may_allocate) {
    std::printf("%lld allocations in %d write()s\n", static_cast<long long>(write_allocs),
                kCounted);
    return;
  }
  EXPECT_EQ(write_allocs, 0) << "allocations in " << kCounted << " write()s";
}

class NoAllocDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!AllocationCounter::available()) GTEST_SKIP() << "allocation hooks off (sanitizer)";
  }
  TestDomain domain_;
};

TEST_F(NoAllocDdsTest, CommandWriteAndTake) {
  if (!AllocationCounter::available()) return;
  Participant master(options_for(domain_, "no-alloc-master"));
  Participant slave(options_for(domain_, "no-alloc-slave"));
  expect_no_alloc<CommandWriter, CommandReader, ForceCommand>(master, slave);
}

TEST_F(NoAllocDdsTest, StateWriteAndTake) {
  if (!AllocationCounter::available()) return;
  Participant slave(options_for(domain_, "no-alloc-slave"));
  Participant master(options_for(domain_, "no-alloc-master"));
  expect_no_alloc<StateWriter, StateReader, SlaveState>(slave, master);
}

// ffteleop/netem_stats: a viewer's take() allocates nothing either. write()
// does (Fast DDS 2.9's reliable asynchronous writer: 5 per write measured),
// which netem's forwarding thread affords once a second, as it does the
// statistics line; so it is only counted.
TEST_F(NoAllocDdsTest, NetemStatsWriteAndTake) {
  if (!AllocationCounter::available()) return;
  Participant netem(options_for(domain_, "no-alloc-netem"));
  Participant view(options_for(domain_, "no-alloc-view"));
  expect_no_alloc<NetemStatsWriter, NetemStatsReader, NetemStatsSample>(netem, view, true);
}

}  // namespace
}  // namespace ffteleop::dds
