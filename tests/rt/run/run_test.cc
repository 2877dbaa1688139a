// The non-real-time side of `brake-hil run`: the publisher thread's per-channel rates (in
// model time, so the counts are exact), the built-in virtual stand's frames, and the
// real-time set-up's warnings.

#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "brake_hil/brake_pipe_t.hpp"
#include "brake_hil/cars_t.hpp"
#include "brake_hil/loop_stats_t.hpp"
#include "brake_hil/stand_command_t.hpp"
#include "brake_hil/valve_state_t.hpp"
#include "config/loader/scenario.h"
#include "drivers/can/brake_stand_codec.h"
#include "drivers/lcm/lcm_publisher.h"
#include "rt/run/publisher_thread.h"
#include "rt/run/rt_setup.h"
#include "rt/run/virtual_stand_source.h"

namespace brake_hil::rt {
namespace {

// Counts messages per channel.
struct Counter {
  void OnMessage(const ::lcm::ReceiveBuffer*, const std::string& channel) {
    if (channel == "BRAKE_HIL_VALVE") ++valve;
    if (channel == "BRAKE_HIL_PIPE") ++pipe;
    if (channel == "BRAKE_HIL_CARS") ++cars;
    if (channel == "BRAKE_HIL_STATS") ++stats;
    if (channel == "BRAKE_HIL_COMMAND") ++command;
    if (channel == "BRAKE_HIL_MOTION") ++motion;
  }
  int valve{0}, pipe{0}, cars{0}, stats{0}, command{0}, motion{0};
};

TEST(PublisherThreadTest, PublishesEachChannelAtItsRateInModelTime) {
  std::string error;
  auto lcm = drivers::lcm::LcmPublisher::Create("memq://", {}, &error);
  ASSERT_NE(lcm, nullptr) << error;
  Counter counter;
  ::lcm::Subscription* sub = lcm->lcm().subscribe("BRAKE_HIL_.*", &Counter::OnMessage, &counter);
  sub->setQueueCapacity(100000);  // memq queues per subscription (default 30)

  SpscRing<drivers::ValveSnapshot> valve(1024);
  SpscRing<drivers::TrainSnapshot> train(128, [](drivers::TrainSnapshot& t) { t.Resize(3, 2); });
  SpscRing<drivers::CommandEvent> commands(16);
  SpscRing<drivers::LoopStats> stats(4);
  // One second of a 1 ms loop: a valve snapshot every tick, a train snapshot every 10 ticks
  // (the loop's grid for cars 50 Hz and pipe 20 Hz), five accepted commands, one stats.
  for (int k = 1; k <= 1000; ++k) {
    drivers::ValveSnapshot* v = valve.TryBeginPush();
    ASSERT_NE(v, nullptr);
    v->step = k;
    v->t_s = k * 1e-3;
    valve.CommitPush();
    if (k % 10 == 0) {
      drivers::TrainSnapshot* t = train.TryBeginPush();
      ASSERT_NE(t, nullptr);
      t->step = k;
      t->t_s = k * 1e-3;
      train.CommitPush();
    }
  }
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(commands.TryPush(drivers::CommandEvent{}));
  ASSERT_TRUE(stats.TryPush(drivers::LoopStats{}));

  PublisherOptions opt;  // valve 50, cars 50, pipe 20, stats 1 Hz
  opt.print_period_s = 0.0;
  PublisherThread publisher(opt, {&valve, &train, &commands, &stats}, lcm.get(), nullptr, nullptr);
  publisher.Start();
  publisher.StopAndFlush();
  while (lcm->lcm().handleTimeout(0) > 0) {
  }
  // First message of a channel at its first snapshot, then one per period on the grid:
  // valve at t = 0.001 and 0.02, 0.04, ..., 1.00; cars at 0.01 and 0.02, ..., 1.00; pipe at
  // 0.01 and 0.05, ..., 1.00.
  EXPECT_EQ(counter.valve, 51);
  EXPECT_EQ(counter.cars, 51);
  EXPECT_EQ(counter.motion, 51) << "the motion channel runs on the cars' schedule";
  EXPECT_EQ(counter.pipe, 21);
  EXPECT_EQ(counter.command, 5) << "every accepted command is published";
  EXPECT_EQ(counter.stats, 1);
  EXPECT_EQ(publisher.lcm_errors(), 0);
  // A train publish counts once whether it carries the pipe, the cars or both: the cars'
  // 51 times plus the 10 pipe times off the cars' grid (0.05, 0.15, ..., 0.95); the motion
  // message counts on its own (51).
  EXPECT_EQ(publisher.messages_published(), 51 + (51 + 10) + 51 + 5 + 1);
}

TEST(VirtualStandSourceTest, SendsValidFramesOnItsScheduleFromTheScenario) {
  config::Scenario scenario;
  scenario.name = "test";
  scenario.duration_s = 1.0;
  config::ScenarioEvent e;
  e.t_s = 0.04;  // frame 2: throttle notch 3, handle still release
  e.power.throttle_notch = 3;
  scenario.events.push_back(e);
  e.t_s = 0.1;  // frame 5: full service, throttle to idle, dynamic brake notch 5
  e.handle.position = models::HandlePosition::kFullService;
  e.power = config::PowerCommand{0, 5};
  scenario.events.push_back(e);
  constexpr std::int64_t kPeriod = 20'000'000;
  constexpr std::int64_t kEpoch = 1'000'000'000'000'000'000;
  VirtualStandSource source(scenario, 0x210, kPeriod, /*start_ns=*/5'000, kEpoch);

  drivers::can::CanFrame frames[16];
  EXPECT_EQ(source.Read(frames, 16, 4'999), 0) << "nothing before the start";
  ASSERT_EQ(source.Read(frames, 16, 5'000), 1);
  ASSERT_EQ(source.Read(frames + 1, 15, 5'000 + 5 * kPeriod), 5);  // frames 1..5 due
  drivers::can::AliveCounterCheck alive;
  for (int k = 0; k < 6; ++k) {
    drivers::can::StandCommand cmd;
    ASSERT_EQ(drivers::can::DecodeCommand(frames[k], 0x210, &cmd),
              drivers::can::RejectReason::kNone)
        << "frame " << k;
    EXPECT_EQ(cmd.counter, k);
    EXPECT_EQ(alive.Check(cmd.counter), k == 0 ? drivers::can::RejectReason::kSkippedCounter
                                               : drivers::can::RejectReason::kNone);
    // The scenario's full service is at 0.1 s = frame 5.
    EXPECT_EQ(cmd.handle, k < 5 ? drivers::can::kHandleRelease : drivers::can::kHandleFullService)
        << "frame " << k;
    EXPECT_EQ(cmd.throttle_notch, (k >= 2 && k < 5) ? 3 : 0) << "frame " << k;
    EXPECT_EQ(cmd.dynamic_brake_notch, k == 5 ? 5 : 0) << "frame " << k;
    EXPECT_EQ(frames[k].data[4], k == 5 ? 0x50 : (k >= 2 ? 0x03 : 0x00)) << "frame " << k;
    EXPECT_EQ(frames[k].rx_time_ns, 5'000 + k * kPeriod + kEpoch);
  }
  EXPECT_EQ(source.counters().frames, 6u);
  // A limit of `max` frames per read is kept; the rest come on the next read.
  EXPECT_EQ(source.Read(frames, 2, 5'000 + 10 * kPeriod), 2);
  EXPECT_EQ(source.Read(frames, 16, 5'000 + 10 * kPeriod), 3);
}

TEST(RtSetupTest, RefusalIsAWarningNamingWhatWasRefused) {
  RtSetupOptions opt;
  opt.lock_memory = false;
  opt.cpu = 1023;  // no such CPU here
  opt.stack_prefault_bytes = 64 * 1024;
  const RtSetupResult r = SetUpRealTime(opt);
  EXPECT_FALSE(r.pinned);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("CPU 1023"), std::string::npos) << r.warnings[0];
}

}  // namespace
}  // namespace brake_hil::rt
