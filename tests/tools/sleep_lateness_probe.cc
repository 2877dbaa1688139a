// Measures how late absolute CLOCK_MONOTONIC sleeps wake up, the way the real-time loop
// sleeps: N periods of P us with clock_nanosleep(TIMER_ABSTIME), lateness = wake time -
// deadline. Prints one line of key=value (ns) for tests/tools/vcan_sandbox_test.sh.
//
//   sleep_lateness_probe [PERIOD_US [COUNT]]

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

std::int64_t ToNs(const timespec& ts) {
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

timespec FromNs(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

}  // namespace

int main(int argc, char** argv) {
  const long period_us = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 1000;
  const long count = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 1000;
  if (period_us <= 0 || count <= 0) {
    std::fprintf(stderr, "usage: sleep_lateness_probe [PERIOD_US>0 [COUNT>0]]\n");
    return 2;
  }
  timespec res{};
  clock_getres(CLOCK_MONOTONIC, &res);
  std::vector<std::int64_t> late(static_cast<std::size_t>(count));
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t start = ToNs(now);
  std::int64_t deadline = start;
  for (long i = 0; i < count; ++i) {
    deadline += period_us * 1000;
    const timespec d = FromNs(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &d, nullptr) != 0) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now);
    late[static_cast<std::size_t>(i)] = ToNs(now) - deadline;
  }
  const std::int64_t elapsed = ToNs(now) - start;
  std::sort(late.begin(), late.end());
  double sum = 0.0;
  for (std::int64_t v : late) sum += static_cast<double>(v);
  const auto at = [&](double q) {
    return late[static_cast<std::size_t>(q * static_cast<double>(count - 1))];
  };
  std::printf(
      "res_ns=%ld period_us=%ld count=%ld elapsed_ns=%lld mean_late_ns=%.0f p50_late_ns=%lld "
      "p99_late_ns=%lld max_late_ns=%lld min_late_ns=%lld\n",
      static_cast<long>(res.tv_nsec), period_us, count, static_cast<long long>(elapsed),
      sum / static_cast<double>(count), static_cast<long long>(at(0.5)),
      static_cast<long long>(at(0.99)), static_cast<long long>(late.back()),
      static_cast<long long>(late.front()));
  return 0;
}
