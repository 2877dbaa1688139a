#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <initializer_list>

namespace brake_hil::rt {

/// The clocks the real-time loop uses. Every call is real-time safe (no allocation, no locks,
/// no exceptions); MonotonicClock makes only clock_gettime / clock_nanosleep calls.
class LoopClock {
 public:
  virtual ~LoopClock() = default;
  /// Monotonic time, ns (CLOCK_MONOTONIC): the loop's schedule.
  virtual std::int64_t NowNs() noexcept = 0;
  /// Sleeps until NowNs() >= t_ns (absolute); returns at once if that time has passed.
  virtual void SleepUntilNs(std::int64_t t_ns) noexcept = 0;
  /// CPU time consumed by the calling thread, ns (CLOCK_THREAD_CPUTIME_ID).
  virtual std::int64_t ThreadCpuNs() noexcept = 0;
  /// Wall-clock time, us since the Unix epoch (CLOCK_REALTIME), for message stamps only.
  virtual std::int64_t WallUtime() noexcept = 0;
};

/// The real clocks. SleepUntilNs uses clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) and
/// retries after a signal (EINTR) unless `stop` (if given) is set, in which case it returns
/// early so that the loop can see the stop request.
class MonotonicClock final : public LoopClock {
 public:
  explicit MonotonicClock(const std::atomic<bool>* stop = nullptr) : stop_(stop) {}
  std::int64_t NowNs() noexcept override;
  void SleepUntilNs(std::int64_t t_ns) noexcept override;
  std::int64_t ThreadCpuNs() noexcept override;
  std::int64_t WallUtime() noexcept override;

 private:
  const std::atomic<bool>* stop_;
};

/// A clock for tests: time moves only when told. SleepUntilNs jumps the monotonic time to the
/// target (plus a scripted overshoot) if it is in the future. ThreadCpuNs can be scripted to
/// simulate compute cost. Wall time = wall_epoch_us + monotonic ns / 1000. No allocation.
class FakeClock final : public LoopClock {
 public:
  static constexpr int kMaxScript = 16;

  explicit FakeClock(std::int64_t start_ns = 0, std::int64_t wall_epoch_us = 0)
      : now_ns_(start_ns), wall_epoch_us_(wall_epoch_us) {}

  std::int64_t NowNs() noexcept override { return now_ns_; }
  void SleepUntilNs(std::int64_t t_ns) noexcept override;
  std::int64_t ThreadCpuNs() noexcept override;
  std::int64_t WallUtime() noexcept override { return wall_epoch_us_ + now_ns_ / 1000; }

  /// Moves monotonic time forward by `ns` (>= 0; negative values are ignored: it is monotonic).
  void AdvanceNs(std::int64_t ns) noexcept {
    if (ns > 0) now_ns_ += ns;
  }
  /// Every later SleepUntilNs to a future target wakes `ns` late (simulated wake-up latency).
  void set_sleep_overshoot_ns(std::int64_t ns) noexcept { overshoot_ns_ = ns > 0 ? ns : 0; }
  /// Scripts ThreadCpuNs(): its i-th call from now on first advances the thread-CPU clock by
  /// steps[i % steps.size()] ns (and, if `advance_now`, the monotonic clock by as much), then
  /// returns the CPU clock. E.g. {0, 600000} with a caller that reads the CPU clock at the start
  /// and end of each tick makes every tick cost 600 us. At most kMaxScript steps (extra ones are
  /// ignored); an empty list means no cost.
  void ScriptThreadCpu(std::initializer_list<std::int64_t> steps_ns, bool advance_now) noexcept;

  std::int64_t cpu_ns() const noexcept { return cpu_ns_; }
  std::int64_t sleep_calls() const noexcept { return sleep_calls_; }
  std::int64_t last_sleep_target_ns() const noexcept { return last_sleep_target_ns_; }

 private:
  std::int64_t now_ns_;
  std::int64_t wall_epoch_us_;
  std::int64_t overshoot_ns_{0};
  std::int64_t cpu_ns_{0};
  std::array<std::int64_t, kMaxScript> script_{};
  int script_len_{0};
  int script_pos_{0};
  bool script_advances_now_{false};
  std::int64_t sleep_calls_{0};
  std::int64_t last_sleep_target_ns_{0};
};

}  // namespace brake_hil::rt
