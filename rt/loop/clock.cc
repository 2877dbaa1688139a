#include "rt/loop/clock.h"

#include <cerrno>
#include <ctime>

namespace brake_hil::rt {
namespace {

std::int64_t Read(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

std::int64_t MonotonicClock::NowNs() noexcept { return Read(CLOCK_MONOTONIC); }

void MonotonicClock::SleepUntilNs(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  // clock_nanosleep returns the error number (it does not set errno).
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop_ != nullptr && stop_->load(std::memory_order_acquire)) return;
  }
}

std::int64_t MonotonicClock::ThreadCpuNs() noexcept { return Read(CLOCK_THREAD_CPUTIME_ID); }

std::int64_t MonotonicClock::WallUtime() noexcept { return Read(CLOCK_REALTIME) / 1000; }

void FakeClock::SleepUntilNs(std::int64_t t_ns) noexcept {
  ++sleep_calls_;
  last_sleep_target_ns_ = t_ns;
  if (t_ns > now_ns_) now_ns_ = t_ns + overshoot_ns_;
}

std::int64_t FakeClock::ThreadCpuNs() noexcept {
  if (script_len_ > 0) {
    const std::int64_t step = script_[script_pos_];
    script_pos_ = (script_pos_ + 1) % script_len_;
    cpu_ns_ += step;
    if (script_advances_now_) now_ns_ += step;
  }
  return cpu_ns_;
}

void FakeClock::ScriptThreadCpu(std::initializer_list<std::int64_t> steps_ns,
                                bool advance_now) noexcept {
  script_len_ = 0;
  for (std::int64_t s : steps_ns) {
    if (script_len_ == kMaxScript) break;
    script_[script_len_++] = s > 0 ? s : 0;
  }
  script_pos_ = 0;
  script_advances_now_ = advance_now;
}

}  // namespace brake_hil::rt
