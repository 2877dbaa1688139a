#include "rt/loop/timing_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace brake_hil::rt {
namespace {

// Exact order statistic of rank ceil(p n) (1-based), the definition Histogram::Percentile
// approximates.
std::int64_t ExactPercentile(std::vector<std::int64_t> v, double p) {
  std::sort(v.begin(), v.end());
  const auto rank = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(p * static_cast<double>(v.size()))));
  return v[static_cast<std::size_t>(rank - 1)];
}

TEST(HistogramTest, RejectsBadLayout) {
  EXPECT_THROW(Histogram(0, 10), std::invalid_argument);
  EXPECT_THROW(Histogram(1000, 1), std::invalid_argument);
}

TEST(HistogramTest, UniformIntegersGiveKnownPercentiles) {
  // Samples 1, 2, ..., 10000 us: p50 = 5000 us, p99 = 9900 us, p99.9 = 9990 us exactly.
  Histogram h(1000, 20000);
  for (std::int64_t i = 1; i <= 10000; ++i) h.Add(i * 1000);
  EXPECT_EQ(h.count(), 10000);
  EXPECT_EQ(h.max(), 10'000'000);
  // A sample of exactly k us lies in bin k ([k, k+1) us); its upper edge is k+1 us: one bin
  // above, the documented resolution.
  EXPECT_EQ(h.Percentile(0.5), 5'001'000);
  EXPECT_EQ(h.Percentile(0.99), 9'901'000);
  EXPECT_EQ(h.Percentile(0.999), 9'991'000);
  EXPECT_EQ(h.Percentile(1.0), 10'000'000);  // capped at the exact max
}

TEST(HistogramTest, RandomDistributionWithinOneBin) {
  // Log-normal-ish compute times around 6 us with a long tail, 1 us bins.
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(std::log(6000.0), 0.6);
  Histogram h(1000, 1000);
  std::vector<std::int64_t> v;
  for (int i = 0; i < 100000; ++i) {
    const auto x = static_cast<std::int64_t>(dist(rng));
    v.push_back(x);
    h.Add(x);
  }
  for (double p : {0.5, 0.9, 0.99, 0.999}) {
    const std::int64_t exact = ExactPercentile(v, p);
    const std::int64_t est = h.Percentile(p);
    EXPECT_GE(est, exact) << "p=" << p;
    EXPECT_LE(est - exact, h.bin_width_ns()) << "p=" << p;
  }
  const double ps[3] = {0.5, 0.99, 0.999};
  std::int64_t out[3];
  h.Percentiles(ps, 3, out);
  EXPECT_EQ(out[0], h.Percentile(0.5));
  EXPECT_EQ(out[1], h.Percentile(0.99));
  EXPECT_EQ(out[2], h.Percentile(0.999));
}

TEST(HistogramTest, OverflowBinReportsTheExactMax) {
  Histogram h(1000, 10);  // bins up to 9 us, then overflow
  for (int i = 0; i < 98; ++i) h.Add(500);
  h.Add(50'000);
  h.Add(70'000);
  EXPECT_EQ(h.Percentile(0.5), 1000);
  EXPECT_EQ(h.Percentile(0.99), 70'000);  // rank 99 is in the overflow bin
  EXPECT_EQ(h.bin(9), 2);
  h.Add(-5);  // negative counts as 0
  EXPECT_EQ(h.bin(0), 99);
  h.Reset();
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.Percentile(0.5), 0);
}

TEST(TimingStatsTest, CountsOverrunsAndFillsLoopStats) {
  TimingStatsOptions o;
  o.compute_bin_ns = 1000;
  o.compute_bins = 100;
  TimingStats s(1'000'000, 50'000, o);
  for (int i = 0; i < 90; ++i) s.AddTick(10'000, 12'000);
  for (int i = 0; i < 10; ++i) s.AddTick(60'000, 61'000);  // over the 50 us budget
  s.AddTick(50'000, 50'000);                               // at the budget: not an overrun
  for (int i = 0; i < 1000; ++i) s.AddWakeup(i < 999 ? 20'000 : 3'000'000);
  s.AddCatchupTicks(3);
  s.AddResync();
  s.AddDeadlineFault();
  EXPECT_EQ(s.ticks(), 101);
  EXPECT_EQ(s.wakeups(), 1000);
  EXPECT_EQ(s.overruns(), 10);

  drivers::LoopStats ls;
  ls.cpu_hist.assign(100, -1);
  ls.can_frames = 77;  // not a timing field: left alone
  s.Fill(&ls);
  EXPECT_EQ(ls.ticks, 101);
  EXPECT_EQ(ls.wakeups, 1000);
  EXPECT_EQ(ls.overruns, 10);
  EXPECT_EQ(ls.catchup_ticks, 3);
  EXPECT_EQ(ls.resyncs, 1);
  EXPECT_EQ(ls.deadline_faults, 1);
  EXPECT_DOUBLE_EQ(ls.period_s, 1e-3);
  EXPECT_DOUBLE_EQ(ls.budget_s, 50e-6);
  // Percentiles are upper bin edges: 10 us -> 11 us; the 60 us p99 edge (61 us) is capped at the
  // exact max.
  EXPECT_DOUBLE_EQ(ls.cpu_p50_s, 11e-6);
  EXPECT_DOUBLE_EQ(ls.cpu_p99_s, 60e-6);
  EXPECT_DOUBLE_EQ(ls.cpu_max_s, 60e-6);
  EXPECT_DOUBLE_EQ(ls.wall_p50_s, 13e-6);
  EXPECT_DOUBLE_EQ(ls.wall_max_s, 61e-6);
  EXPECT_DOUBLE_EQ(ls.late_p50_s, 21e-6);
  EXPECT_DOUBLE_EQ(ls.late_p999_s, 21e-6);  // rank 999 of 1000 is still a 20 us sample
  EXPECT_DOUBLE_EQ(ls.late_max_s, 3e-3);
  EXPECT_DOUBLE_EQ(ls.cpu_hist_bin_s, 1e-6);
  ASSERT_EQ(ls.cpu_hist.size(), 100u);
  EXPECT_EQ(ls.cpu_hist[10], 90);
  EXPECT_EQ(ls.cpu_hist[60], 10);
  EXPECT_EQ(ls.cpu_hist[50], 1);
  EXPECT_EQ(ls.cpu_hist[0], 0);
  EXPECT_EQ(ls.can_frames, 77);
  // A shorter vector is filled, not resized.
  drivers::LoopStats small;
  small.cpu_hist.assign(20, 0);
  s.Fill(&small);
  EXPECT_EQ(small.cpu_hist.size(), 20u);
  EXPECT_EQ(small.cpu_hist[10], 90);
}

TEST(TimingStatsTest, RejectsBadOptions) {
  EXPECT_THROW(TimingStats(0, 1), std::invalid_argument);
  EXPECT_THROW(TimingStats(1, 0), std::invalid_argument);
  TimingStatsOptions o;
  o.lateness_bins = 1;
  EXPECT_THROW(TimingStats(1000, 500, o), std::invalid_argument);
}

}  // namespace
}  // namespace brake_hil::rt
