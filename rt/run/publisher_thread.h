#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>

#include "drivers/common/hil_snapshot.h"
#include "rt/loop/spsc_ring.h"

namespace brake_hil::drivers::lcm {
class LcmPublisher;
}
namespace brake_hil::drivers::can {
class SocketCan;
}

namespace brake_hil::rt {

/// Rates of the outputs (Hz for LCM channels, periods for the CAN frames to the stand).
struct PublisherOptions {
  double valve_hz{50.0};
  double cars_hz{50.0};  ///< BRAKE_HIL_CARS and BRAKE_HIL_MOTION (one schedule)
  double pipe_hz{20.0};
  double stats_hz{1.0};
  std::uint32_t gauges_id{0x310};
  std::uint32_t status_id{0x311};
  double gauges_period_s{0.050};
  double status_period_s{0.050};
  double mr_psig{140.0};         ///< main reservoir shown on the gauge (constant in the model)
  double poll_period_s{0.0005};  ///< how often the thread looks at the rings
  double print_period_s{1.0};    ///< status line on stdout; <= 0 = never
  int rear_car{0};               ///< 0-based index of the car shown in the status line
  /// SCHED_FIFO priority of this thread (0 = normal scheduler). Below the loop's: it only
  /// shortens the frame-to-LCM latency under load (it sleeps between polls).
  int fifo_priority{0};
};

/// The non-real-time side: drains the loop's rings and publishes them over LCM at the
/// configured per-channel rates (the motion channel at the cars' rate), sends the gauge
/// (with the locomotive speed, m/s to mph here) and status frames back to the stand, and
/// prints a status line once a second. Nothing here can slow the loop: the rings drop (and
/// count) when this thread falls behind; LCM send errors and CAN TX errors are counted.
class PublisherThread {
 public:
  struct Rings {
    SpscRing<drivers::ValveSnapshot>* valve{nullptr};
    SpscRing<drivers::TrainSnapshot>* train{nullptr};
    SpscRing<drivers::CommandEvent>* command{nullptr};
    SpscRing<drivers::LoopStats>* stats{nullptr};
  };

  /// `lcm` and `can_tx` may be null (no LCM / no CAN back to the stand).
  PublisherThread(const PublisherOptions& options, const Rings& rings,
                  drivers::lcm::LcmPublisher* lcm, drivers::can::SocketCan* can_tx,
                  std::FILE* status_out);
  ~PublisherThread();

  /// Starts the thread. Returns "" or a warning (the requested priority was refused).
  std::string Start();
  /// Drains what is left in the rings, publishes it and joins the thread.
  void StopAndFlush();

  std::int64_t lcm_errors() const { return lcm_errors_.load(); }
  std::int64_t can_tx_errors() const { return can_tx_errors_.load(); }
  std::int64_t gauge_frames_sent() const { return gauge_frames_.load(); }
  std::int64_t messages_published() const { return published_.load(); }
  /// The last statistics received. Read it only after StopAndFlush() (the thread is joined).
  const drivers::LoopStats& last_stats() const { return stats_; }

 private:
  void Main();
  void Drain();
  void SendCan(std::int64_t now_ns);
  void Print();

  PublisherOptions options_;
  Rings rings_;
  drivers::lcm::LcmPublisher* lcm_;
  drivers::can::SocketCan* can_tx_;
  std::FILE* status_out_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> lcm_errors_{0}, can_tx_errors_{0}, gauge_frames_{0}, published_{0};

  // Owned by the thread.
  drivers::ValveSnapshot valve_{};
  bool have_valve_{false};
  drivers::TrainSnapshot train_{};
  drivers::LoopStats stats_{};
  bool have_stats_{false};
  // Channel schedules in model time (steps), CAN and printing in wall time.
  double next_valve_t_{0.0}, next_cars_t_{0.0}, next_pipe_t_{0.0};
  std::int64_t next_gauges_ns_{0}, next_status_ns_{0}, next_print_ns_{0};
  std::uint8_t status_counter_{0};
};

}  // namespace brake_hil::rt
