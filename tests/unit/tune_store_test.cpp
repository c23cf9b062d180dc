// The tune's run store (lab/tune/tune_store; docs/tuning.md §6): rows in the
// sweep's format, found again by key and digest after a restart, a cut last
// line dropped, another header discarded, the outcome read back from the row
// (what the objective sees, fresh or reused).
#include "lab/tune/tune_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "lab/tune/tune_spec.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

class TuneStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffteleop-tune-store-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string file = (dir_ / "t.pbtxt").string();
    std::ofstream(file) << "controllers: \"direct\" controllers: \"tuning\"\n"
                           "tune { param { path: \"backstepping.g1\" from: 1 to: 3 "
                           "controllers: \"tuning\" }\n"
                           "objective { term { metric: \"rise_time_s\" } } }\n";
    tune_ = load_tune(file);
  }
  void TearDown() override { fs::remove_all(dir_); }

  SweepOutcome outcome(double rise) {
    SweepOutcome o;
    o.metrics.rise_time_s = rise;
    o.metrics.control_tv_n = 0.123456789012345;
    o.metrics.duration_s = 60;
    o.diverged = rise > 5;
    return o;
  }

  fs::path dir_;
  TuneExperiment tune_;
};

TEST_F(TuneStoreTest, RowsFoundAgainByKeyAndDigest) {
  const SweepTable table(tune_.experiment);
  const std::string out = (dir_ / "out").string();
  const SweepPoint a = tune_point(tune_, "tuning", {2.5});
  const SweepPoint b = tune_point(tune_, "tuning", {1.5});
  const SweepPoint base = tune_point(tune_, "direct", {2.5});
  EXPECT_EQ(base.key, "direct");
  {
    TuneStore store(out, table);
    EXPECT_EQ(store.rows_loaded(), 0u);
    EXPECT_FALSE(store.find(a));
    const SweepOutcome back = store.append(a, outcome(2.25));
    // What the objective sees: the row's 9 significant digits.
    EXPECT_EQ(*back.metrics.rise_time_s, 2.25);
    EXPECT_EQ(back.metrics.control_tv_n, 0.123456789);
    EXPECT_FALSE(back.metrics.puncture_overshoot_mps);
    store.append(b, outcome(7));
    store.append(base, outcome(1.5));
    store.finalize({base.key, a.key});
  }
  std::ofstream(out + "/results.csv", std::ios::app) << "3,tuning|backstepping.g1=3,abc";  // cut
  TuneStore again(out, table);
  EXPECT_EQ(again.rows_loaded(), 3u);
  ASSERT_TRUE(again.find(a));
  EXPECT_EQ(*again.find(a)->metrics.rise_time_s, 2.25);
  EXPECT_EQ(again.find(a)->metrics.control_tv_n, 0.123456789);
  EXPECT_TRUE(again.find(b)->diverged);
  EXPECT_EQ(again.find(base)->metrics.duration_s, 60);
  SweepPoint changed = a;
  changed.digest = "0000000000000000";  // another configuration under the same key
  EXPECT_FALSE(again.find(changed));
  // finalize() put the asked keys first, the rest after.
  std::ifstream csv(out + "/results.csv");
  std::string header, first, second, third;
  std::getline(csv, header);
  std::getline(csv, first);
  std::getline(csv, second);
  std::getline(csv, third);
  EXPECT_TRUE(first.starts_with("0,direct,"));
  EXPECT_TRUE(second.starts_with("1,tuning|backstepping.g1=2.5,"));
  EXPECT_TRUE(third.starts_with("2,tuning|backstepping.g1=1.5,"));
}

TEST_F(TuneStoreTest, AnotherHeaderKeepsNothing) {
  const SweepTable table(tune_.experiment);
  const std::string out = (dir_ / "out").string();
  {
    TuneStore store(out, table);
    store.append(tune_point(tune_, "tuning", {2}), outcome(2));
  }
  std::string text;
  {
    std::ifstream in(out + "/results.csv");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::ofstream(out + "/results.csv") << "index,key,digest,other\n"
                                      << text.substr(text.find('\n') + 1);
  TuneStore again(out, table);
  EXPECT_EQ(again.rows_loaded(), 0u);
}

TEST(TuneCsv, SplitsQuotedFields) {
  EXPECT_EQ(split_csv_line("a,\"b,c\",,\"d\"\"e\""),
            (std::vector<std::string>{"a", "b,c", "", "d\"e"}));
  const SweepOutcome o =
      outcome_from_csv({"key", "diverged", "rise_time_s", "impact_force_n", "finite"},
                       {"k", "true", "1.5", "", "false"});
  EXPECT_TRUE(o.diverged);
  EXPECT_EQ(*o.metrics.rise_time_s, 1.5);
  EXPECT_FALSE(o.metrics.impact_force_n);
  EXPECT_FALSE(o.metrics.finite);
}

}  // namespace
}  // namespace ffteleop
