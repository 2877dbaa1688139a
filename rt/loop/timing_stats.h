#pragma once

#include <cstdint>
#include <vector>

#include "drivers/common/hil_snapshot.h"

namespace brake_hil::rt {

/// Fixed-bin histogram of non-negative integer samples (ns). Bin i < num_bins - 1 counts
/// [i, i + 1) * bin_width; the last bin counts everything from (num_bins - 1) * bin_width up.
/// Negative samples count as 0. Storage is allocated by the constructor only.
class Histogram {
 public:
  /// bin_width_ns >= 1, num_bins >= 2; throws std::invalid_argument otherwise.
  Histogram(std::int64_t bin_width_ns, int num_bins);

  void Add(std::int64_t value_ns) noexcept;
  void Reset() noexcept;

  std::int64_t count() const noexcept { return count_; }
  /// Exact largest sample (0 if empty).
  std::int64_t max() const noexcept { return max_; }
  std::int64_t bin_width_ns() const noexcept { return bin_width_ns_; }
  int num_bins() const noexcept { return static_cast<int>(bins_.size()); }
  std::int64_t bin(int i) const noexcept { return bins_[i]; }

  /// The p-quantile (p in [0, 1]) from the bins: the upper edge of the bin that holds the
  /// sample of rank max(1, ceil(p * count)), capped at max(). So the result is never below the
  /// exact order statistic and at most one bin width above it (the resolution of the
  /// percentile is the bin width); a quantile in the overflow bin reports max(). 0 if empty.
  std::int64_t Percentile(double p) const noexcept;
  /// Several quantiles in one pass; `p` ascending, results in `out` (n entries).
  void Percentiles(const double* p, int n, std::int64_t* out) const noexcept;

 private:
  std::int64_t bin_width_ns_;
  std::vector<std::int64_t> bins_;
  std::int64_t count_{0};
  std::int64_t max_{0};
};

/// Bin layout of the loop's histograms. Defaults: compute time 1 us bins up to 1 ms (twice the
/// 500 us budget); wake-up lateness 1 us bins up to 10 ms (the catch-up bound at 1 ms). The
/// percentiles' resolution is the bin width: 1 us.
struct TimingStatsOptions {
  std::int64_t compute_bin_ns{1000};
  int compute_bins{1000};
  std::int64_t lateness_bin_ns{1000};
  int lateness_bins{10000};
};

/// Timing of the real-time loop: per-tick compute time (thread CPU and wall), per-wakeup
/// lateness, and fault counters. Cumulative since construction. No allocation after
/// construction; every member function but the constructor is noexcept.
class TimingStats {
 public:
  /// period_ns >= 1, budget_ns >= 1; throws std::invalid_argument on bad options.
  TimingStats(std::int64_t period_ns, std::int64_t budget_ns,
              const TimingStatsOptions& options = {});

  /// One model tick's compute time. An overrun is a tick whose thread CPU time exceeds the
  /// budget.
  void AddTick(std::int64_t cpu_ns, std::int64_t wall_ns) noexcept;
  /// One wakeup's lateness (actual wake time - scheduled time).
  void AddWakeup(std::int64_t lateness_ns) noexcept;
  void AddCatchupTicks(std::int64_t n) noexcept { catchup_ticks_ += n; }
  void AddResync() noexcept { ++resyncs_; }
  void AddDeadlineFault() noexcept { ++deadline_faults_; }

  const Histogram& cpu() const noexcept { return cpu_; }
  const Histogram& wall() const noexcept { return wall_; }
  const Histogram& lateness() const noexcept { return late_; }
  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::int64_t budget_ns() const noexcept { return budget_ns_; }
  std::int64_t ticks() const noexcept { return cpu_.count(); }
  std::int64_t wakeups() const noexcept { return late_.count(); }
  std::int64_t overruns() const noexcept { return overruns_; }
  std::int64_t catchup_ticks() const noexcept { return catchup_ticks_; }
  std::int64_t resyncs() const noexcept { return resyncs_; }
  std::int64_t deadline_faults() const noexcept { return deadline_faults_; }

  /// Fills the timing fields of `out`: ticks, wakeups, period_s, budget_s, overruns,
  /// catchup_ticks, resyncs, deadline_faults, cpu/wall p50/p99/max, late p50/p99/p999/max,
  /// cpu_hist_bin_s and cpu_hist. cpu_hist is copied into the existing vector without resizing
  /// it (size it to cpu().num_bins() at start-up; a shorter vector gets the first bins only).
  /// Leaves every other field alone.
  void Fill(drivers::LoopStats* out) const noexcept;

 private:
  std::int64_t period_ns_;
  std::int64_t budget_ns_;
  Histogram cpu_;
  Histogram wall_;
  Histogram late_;
  std::int64_t overruns_{0};
  std::int64_t catchup_ticks_{0};
  std::int64_t resyncs_{0};
  std::int64_t deadline_faults_{0};
};

}  // namespace brake_hil::rt
