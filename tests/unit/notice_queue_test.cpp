// live::NoticeQueue: lines pushed from a loop come out on stderr as
// "<program>: <line>", in order, from the queue's own thread; a full ring
// drops and counts, and stop() says how many; long lines are cut; after
// stop() a push is written at once.
#include "common/edge/live/notice_queue.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace ffteleop::live {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(NoticeQueueTest, LinesComeOutInOrderWithTheProgramName) {
  ::testing::internal::CaptureStderr();
  {
    NoticeQueue q("prog", 16);
    EXPECT_TRUE(q.push("first"));
    EXPECT_TRUE(q.pushf("second %d %s", 2, "x"));
    q.flush();
    q.stop();
  }
  const std::vector<std::string> lines = lines_of(::testing::internal::GetCapturedStderr());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "prog: first");
  EXPECT_EQ(lines[1], "prog: second 2 x");
}

TEST(NoticeQueueTest, AFullRingDropsCountsAndReportsAtStop) {
  ::testing::internal::CaptureStderr();
  std::uint64_t dropped = 0;
  int accepted = 0;
  {
    NoticeQueue q("prog", 2, std::chrono::milliseconds(50));
    for (int i = 0; i < 1000; ++i) accepted += q.push("line " + std::to_string(i)) ? 1 : 0;
    dropped = q.dropped();
    q.stop();
  }
  const std::vector<std::string> lines = lines_of(::testing::internal::GetCapturedStderr());
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(static_cast<std::uint64_t>(accepted) + dropped, 1000u);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(accepted) + 1);
  EXPECT_EQ(lines.back(),
            "prog: " + std::to_string(dropped) + " notices dropped (the notice queue was full)");
  EXPECT_EQ(lines.front(), "prog: line 0");
}

TEST(NoticeQueueTest, ALongLineIsCutAndMarked) {
  ::testing::internal::CaptureStderr();
  {
    NoticeQueue q("prog", 4);
    q.push(std::string(NoticeQueue::kLineCapacity + 100, 'a'));
    q.pushf("%s", std::string(NoticeQueue::kLineCapacity + 100, 'b').c_str());
    q.stop();
  }
  const std::vector<std::string> lines = lines_of(::testing::internal::GetCapturedStderr());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 6 + NoticeQueue::kLineCapacity);
  EXPECT_EQ(lines[0].substr(lines[0].size() - 4), "a...");
  EXPECT_EQ(lines[1].size(), 6 + NoticeQueue::kLineCapacity - 1);  // vsnprintf keeps its NUL
  EXPECT_EQ(lines[1].substr(lines[1].size() - 4), "b...");
}

TEST(NoticeQueueTest, AfterStopAPushIsWrittenAtOnce) {
  NoticeQueue q("prog", 4);
  q.stop();
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(q.push("late"));
  EXPECT_TRUE(q.pushf("later %d", 3));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "prog: late\nprog: later 3\n");
}

}  // namespace
}  // namespace ffteleop::live
