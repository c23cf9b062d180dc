// EventMonitor's records of flagged samples and its exit summary of a
// recording that could not be written.
#include "common/edge/live/event_monitor.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/edge/record/recording_reader.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

class EventMonitorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("EventMonitor.") + info->name() + "." + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path() const { return (dir_ / "run.ffrec").string(); }
  static RecordingWriterOptions sync() {
    RecordingWriterOptions o;
    o.synchronous = true;
    return o;
  }
  fs::path dir_;
};

TEST_F(EventMonitorTest, AFlaggedSampleIsRecordedWithTheFieldAndTheValueReceived) {
  {
    RecordingWriter w(path(), RecordingHeader{}, sync());
    EventMonitor monitor(w, "prog");
    monitor.rejected_on_wire(42, RejectReason::kOutOfRange, "phase", 7);
    w.close();
  }
  const Recording r = read_recording(path());
  ASSERT_EQ(r.events.size(), 2u);  // + STOP
  EXPECT_EQ(r.events[0].kind, EventKind::kSampleRejected);
  EXPECT_EQ(r.events[0].stamp_ns, 42);
  EXPECT_EQ(r.events[0].value, static_cast<double>(RejectReason::kOutOfRange));
  EXPECT_EQ(r.events[0].detail, "out_of_range: phase 7");
}

TEST_F(EventMonitorTest, TheSummarySaysWhenTheRecordingIsIncomplete) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  RecordingWriter w(path(), RecordingHeader{}, sync());
  EventMonitor monitor(w, "prog");
  const std::uint64_t counts[kRejectReasonCount] = {};
  ::testing::internal::CaptureStderr();
  monitor.print_summary("commands", counts);
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("incomplete"), std::string::npos) << err;

  // The disk fills: the writer's descriptor now writes to /dev/full.
  const int full = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(full, 0);
  int fd = -1;
  for (const auto& entry : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    if (fs::read_symlink(entry.path(), ec) == fs::canonical(path())) {
      fd = std::stoi(entry.path().filename().string());
    }
  }
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::dup2(full, fd), fd);
  ::close(full);
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(w.event(1, EventKind::kInfo));
  monitor.print_summary("commands", counts);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("prog: recording " + path() +
                     " is incomplete: writing it failed: write: No space left on device"),
            std::string::npos)
      << err;
  EXPECT_THROW(w.close(), std::runtime_error);
}

}  // namespace
}  // namespace ffteleop
