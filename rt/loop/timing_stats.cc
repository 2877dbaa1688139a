#include "rt/loop/timing_stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace brake_hil::rt {
namespace {

Histogram MakeHistogram(const char* what, std::int64_t bin_width_ns, int num_bins) {
  if (bin_width_ns < 1 || num_bins < 2)
    throw std::invalid_argument(std::string("TimingStats: ") + what +
                                " histogram needs bin width >= 1 ns and >= 2 bins (got " +
                                std::to_string(bin_width_ns) + " ns, " + std::to_string(num_bins) +
                                " bins)");
  return Histogram(bin_width_ns, num_bins);
}

double Seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

Histogram::Histogram(std::int64_t bin_width_ns, int num_bins) : bin_width_ns_(bin_width_ns) {
  if (bin_width_ns < 1 || num_bins < 2)
    throw std::invalid_argument("Histogram: bin width must be >= 1 ns and bins >= 2");
  bins_.assign(static_cast<std::size_t>(num_bins), 0);
}

void Histogram::Add(std::int64_t value_ns) noexcept {
  const std::int64_t v = value_ns > 0 ? value_ns : 0;
  const std::int64_t last = static_cast<std::int64_t>(bins_.size()) - 1;
  const std::int64_t i = std::min(v / bin_width_ns_, last);
  ++bins_[static_cast<std::size_t>(i)];
  ++count_;
  if (v > max_) max_ = v;
}

void Histogram::Reset() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = 0;
  max_ = 0;
}

void Histogram::Percentiles(const double* p, int n, std::int64_t* out) const noexcept {
  if (count_ == 0) {
    for (int j = 0; j < n; ++j) out[j] = 0;
    return;
  }
  const int nb = num_bins();
  std::int64_t cum = 0;
  int i = 0;
  for (int j = 0; j < n; ++j) {
    const double pj = std::clamp(p[j], 0.0, 1.0);
    const std::int64_t rank = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::ceil(pj * static_cast<double>(count_))));
    // Advance to the first bin whose cumulative count reaches the rank (ranks are ascending,
    // so the scan resumes where the previous quantile stopped).
    while (i < nb && cum + bins_[i] < rank) cum += bins_[i++];
    if (i >= nb - 1)
      out[j] = max_;
    else
      out[j] = std::min(static_cast<std::int64_t>(i + 1) * bin_width_ns_, max_);
  }
}

std::int64_t Histogram::Percentile(double p) const noexcept {
  std::int64_t v = 0;
  Percentiles(&p, 1, &v);
  return v;
}

TimingStats::TimingStats(std::int64_t period_ns, std::int64_t budget_ns,
                         const TimingStatsOptions& options)
    : period_ns_(period_ns),
      budget_ns_(budget_ns),
      cpu_(MakeHistogram("compute", options.compute_bin_ns, options.compute_bins)),
      wall_(MakeHistogram("compute", options.compute_bin_ns, options.compute_bins)),
      late_(MakeHistogram("lateness", options.lateness_bin_ns, options.lateness_bins)) {
  if (period_ns < 1) throw std::invalid_argument("TimingStats: period must be >= 1 ns");
  if (budget_ns < 1) throw std::invalid_argument("TimingStats: budget must be >= 1 ns");
}

void TimingStats::AddTick(std::int64_t cpu_ns, std::int64_t wall_ns) noexcept {
  cpu_.Add(cpu_ns);
  wall_.Add(wall_ns);
  // A compute overrun needs both clocks over the budget: a tick cannot use more CPU than the
  // wall time it spans, so cpu > wall is the thread-CPU clock's granularity (User-Mode Linux
  // accounts thread CPU time in 10 ms jiffies), and wall > cpu alone is preemption, which the
  // lateness statistics already show.
  if (std::min(cpu_ns, wall_ns) > budget_ns_) ++overruns_;
}

void TimingStats::AddWakeup(std::int64_t lateness_ns) noexcept { late_.Add(lateness_ns); }

void TimingStats::Fill(drivers::LoopStats* out) const noexcept {
  out->ticks = ticks();
  out->wakeups = wakeups();
  out->period_s = Seconds(period_ns_);
  out->budget_s = Seconds(budget_ns_);
  out->overruns = overruns_;
  out->catchup_ticks = catchup_ticks_;
  out->resyncs = resyncs_;
  out->deadline_faults = deadline_faults_;
  static constexpr double kP2[2] = {0.5, 0.99};
  static constexpr double kP3[3] = {0.5, 0.99, 0.999};
  std::int64_t v[3];
  cpu_.Percentiles(kP2, 2, v);
  out->cpu_p50_s = Seconds(v[0]);
  out->cpu_p99_s = Seconds(v[1]);
  out->cpu_max_s = Seconds(cpu_.max());
  wall_.Percentiles(kP2, 2, v);
  out->wall_p50_s = Seconds(v[0]);
  out->wall_p99_s = Seconds(v[1]);
  out->wall_max_s = Seconds(wall_.max());
  late_.Percentiles(kP3, 3, v);
  out->late_p50_s = Seconds(v[0]);
  out->late_p99_s = Seconds(v[1]);
  out->late_p999_s = Seconds(v[2]);
  out->late_max_s = Seconds(late_.max());
  out->cpu_hist_bin_s = Seconds(cpu_.bin_width_ns());
  const std::size_t n = std::min(out->cpu_hist.size(), static_cast<std::size_t>(cpu_.num_bins()));
  for (std::size_t i = 0; i < n; ++i) out->cpu_hist[i] = cpu_.bin(static_cast<int>(i));
}

}  // namespace brake_hil::rt
