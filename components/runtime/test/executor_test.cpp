#include "swarmsight/runtime/executor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace swarmsight::runtime {
namespace {

/// Waits for `pred` with a deadline (no sleeping as synchronisation).
template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds deadline = std::chrono::milliseconds(3000)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::yield();
  }
  return true;
}

TEST(Executor, RunsPostedWorkInOrderOnOneThread) {
  Clock clock;
  Executor sut("test", clock);
  sut.start();
  std::vector<int> order;
  std::atomic<int> done{0};
  std::thread::id tid;
  for (int i = 0; i < 100; ++i)
    sut.post([&, i] {
      if (i == 0) tid = std::this_thread::get_id();
      EXPECT_EQ(std::this_thread::get_id(), tid);
      order.push_back(i);
      ++done;
    });
  ASSERT_TRUE(wait_for([&] { return done == 100; }));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[i], i);
  sut.stop();
}

TEST(Executor, WallTimerFiresPeriodically) {
  Clock clock;
  Executor sut("test", clock);
  std::atomic<int> ticks{0};
  sut.add_timer(0.01, [&] { ++ticks; });
  sut.start();
  ASSERT_TRUE(wait_for([&] { return ticks >= 5; }));
  sut.stop();
}

TEST(Executor, SimTimerFollowsClockNotWallTime) {
  Clock clock(Clock::Source::kSim);
  Executor sut("test", clock);
  std::atomic<int> ticks{0};
  sut.add_timer(1.0, [&] { ++ticks; });
  sut.start();
  clock.set_sim_time(100.0);  // anchors the timer: first tick due at 101
  // Waiting wall time does nothing while sim time stands still.
  std::mutex m;
  std::condition_variable cv;
  {
    std::unique_lock<std::mutex> l(m);
    cv.wait_for(l, std::chrono::milliseconds(150));
  }
  EXPECT_EQ(ticks, 0);
  clock.set_sim_time(101.0);
  ASSERT_TRUE(wait_for([&] { return ticks == 1; }));
  clock.set_sim_time(102.0);
  ASSERT_TRUE(wait_for([&] { return ticks == 2; }));
  sut.stop();
}

TEST(Executor, LaggingTimerFiresOnceThenReanchors) {
  Clock clock(Clock::Source::kSim);
  Executor sut("test", clock);
  std::atomic<int> ticks{0};
  clock.set_sim_time(1.0);
  sut.add_timer(1.0, [&] { ++ticks; });
  sut.start();
  clock.set_sim_time(10.5);  // nine periods late
  ASSERT_TRUE(wait_for([&] { return ticks >= 1; }));
  clock.set_sim_time(10.6);
  {
    std::atomic<bool> flushed{false};
    sut.post([&] { flushed = true; });
    ASSERT_TRUE(wait_for([&] { return flushed.load(); }));
  }
  EXPECT_LE(ticks, 2);  // no burst of nine catch-up calls
  sut.stop();
}

TEST(Executor, ExceptionInCallbackIsCountedAndLoopSurvives) {
  Clock clock;
  Executor sut("test", clock);
  std::string error;
  sut.on_callback_error([&](const std::string& e) { error = e; });
  sut.start();
  std::atomic<bool> after{false};
  sut.post([] { throw std::runtime_error("boom"); });
  sut.post([&] { after = true; });
  ASSERT_TRUE(wait_for([&] { return after.load(); }));
  EXPECT_EQ(sut.callback_errors(), 1u);
  EXPECT_EQ(error, "boom");
  sut.stop();
}

TEST(Executor, RejectsNonPositivePeriod) {
  Clock clock;
  Executor sut("test", clock);
  EXPECT_THROW(sut.add_timer(0.0, [] {}), std::invalid_argument);
  EXPECT_THROW(sut.add_timer(-1.0, [] {}), std::invalid_argument);
}

TEST(Clock, SimTimeNeverGoesBack) {
  Clock sut(Clock::Source::kSim);
  EXPECT_FALSE(sut.started());
  EXPECT_TRUE(sut.set_sim_time(5.0));
  EXPECT_FALSE(sut.set_sim_time(4.0));
  EXPECT_DOUBLE_EQ(sut.now(), 5.0);
  EXPECT_EQ(sut.sim_time_backwards(), 1u);
}

// Issue 17 item 5: a /clock that jumps back (a reordered sample, a restarted
// simulator) must not run a sim-time timer twice or wake one early.
TEST(Clock, BackwardsJumpIsRefusedCountedAndTimersKeepTheirSchedule) {
  Clock clock(Clock::Source::kSim);
  Executor sut("test", clock);
  std::atomic<int> ticks{0};
  clock.set_sim_time(100.0);
  sut.add_timer(1.0, [&] { ++ticks; });  // the clock runs: first tick due at 101
  sut.start();
  auto flush = [&] {
    std::atomic<bool> flushed{false};
    sut.post([&] { flushed = true; });
    return wait_for([&] { return flushed.load(); });
  };
  clock.set_sim_time(101.0);
  ASSERT_TRUE(wait_for([&] { return ticks == 1; }));
  // Back to the start of the simulation, then a small reorder, then NaN.
  EXPECT_FALSE(clock.set_sim_time(0.0));
  EXPECT_FALSE(clock.set_sim_time(100.999));
  EXPECT_FALSE(clock.set_sim_time(std::nan("")));
  EXPECT_DOUBLE_EQ(clock.now(), 101.0);
  EXPECT_EQ(clock.sim_time_backwards(), 3u);
  // Time moves on from where it was: the next tick is at 102, not earlier.
  EXPECT_TRUE(clock.set_sim_time(101.5));
  ASSERT_TRUE(flush());
  EXPECT_EQ(ticks, 1);
  EXPECT_TRUE(clock.set_sim_time(102.0));
  ASSERT_TRUE(wait_for([&] { return ticks == 2; }));
  sut.stop();
}

TEST(Clock, MessageTimeRoundTrips) {
  const auto m = to_msg_time(12.25);
  EXPECT_EQ(m.sec(), 12);
  EXPECT_EQ(m.nanosec(), 250000000u);
  EXPECT_DOUBLE_EQ(from_msg_time(m), 12.25);
  EXPECT_EQ(to_msg_time(1.9999999999).sec(), 2);
}

}  // namespace
}  // namespace swarmsight::runtime
