// Benchmarks of the physics core.
//
// BM_CoupledStep/CARS/EPC: one AirBrakeSystem::Step() (26C valve + brake pipe + one CCU per
//   car, SSP-RK3) for a freight-100 train resized to CARS cars and EPC pipe elements per car,
//   in an active state: 1 s of model time starting once a full-service application has
//   reached the rear car (at least 15 s after it; the start is the t_start_s counter),
//   replayed from a snapshot as often as the iteration count needs. Counters: items/s
//   (steps/s), per_car (CPU time per step and car, shown in ns; same clock as items/s),
//   nodes and t_start_s.
// BM_SimulateFullService: the whole `brake-hil simulate` full-service run (freight-100,
//   config/scenarios/full-service.yaml) without CSV output. Counter: realtime_ratio
//   (simulated s / wall s).
//
// The configuration comes from the source tree (BRAKE_HIL_SOURCE_DIR, set by CMake).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "config/loader/scenario.h"
#include "config/loader/train_config.h"
#include "models/air_brake/air_brake_system.h"
#include "rt/sim/simulate.h"
#include "tests/bench/warm_up.h"

#ifndef BRAKE_HIL_SOURCE_DIR
#error "BRAKE_HIL_SOURCE_DIR must be defined by the build"
#endif

namespace {

namespace cfg = brake_hil::config;
namespace models = brake_hil::models;

const std::string kSourceDir = BRAKE_HIL_SOURCE_DIR;
const std::string kTrain = kSourceDir + "/config/trains/freight-100.yaml";
const std::string kFullService = kSourceDir + "/config/scenarios/full-service.yaml";

// The timed state: a full-service application at t = 0, run for at least kMinWarmupS of model
// time AND until the rear car's valve has left release, i.e. until the reduction has reached
// every car. Then the ER is down, the relay exhausts, the pipe flows along its whole length
// and every CCU is applying or lapped. (A fixed 15 s would leave most of a long train idle and
// fully charged, where the orifice flows short-cut to zero: 1000 cars would look cheaper per
// car than they are.)
constexpr double kMinWarmupS = 15.0;
constexpr double kMaxWarmupS = 600.0;
// Timed steps start again from that snapshot every kStepsPerWindow steps (1 s of model time),
// so every train size is timed in the same active window however many iterations the library
// runs (a 10-car train runs several hundred thousand, minutes of model time, and would
// otherwise settle into lap).
constexpr std::int64_t kStepsPerWindow = 1000;

struct ActiveTrain {
  std::unique_ptr<models::AirBrakeSystem> system;  // nullptr if the warm-up failed
  double start_s{0.0};
  std::string error;
};

// Warm-up is done once per (cars, elements per car) and process: the library calls a
// benchmark function several times (iteration-count probing, repetitions).
const ActiveTrain& GetActiveTrain(int cars, int epc) {
  static std::map<std::pair<int, int>, ActiveTrain> cache;
  auto it = cache.find({cars, epc});
  if (it != cache.end()) return it->second;
  ActiveTrain& a = cache[{cars, epc}];
  cfg::TrainConfig train = cfg::LoadTrain(kTrain);
  cfg::ResizeTrain(&train, cars, epc);
  auto system = std::make_unique<models::AirBrakeSystem>(train.air_brake);
  a.error = brake_hil::bench::WarmUpFullService(system.get(), kMinWarmupS, kMaxWarmupS);
  if (!a.error.empty()) return a;
  a.start_s = system->time_s();
  a.system = std::move(system);
  return a;
}

void BM_CoupledStep(benchmark::State& state) {
  const int cars = static_cast<int>(state.range(0));
  const int epc = static_cast<int>(state.range(1));
  const ActiveTrain& active = GetActiveTrain(cars, epc);
  if (!active.system) {
    state.SkipWithError(active.error.c_str());
    return;
  }
  auto system = std::make_unique<models::AirBrakeSystem>(*active.system);

  bool ok = true;
  std::int64_t in_window = 0;
  for (auto _ : state) {
    if (in_window == kStepsPerWindow) {
      // Copy assignment between equal-sized objects: no allocation; untimed anyway.
      state.PauseTiming();
      *system = *active.system;
      in_window = 0;
      state.ResumeTiming();
    }
    const models::StepStatus status = system->Step();
    ++in_window;
    ok = ok && status == models::StepStatus::kOk;
    benchmark::DoNotOptimize(status);
    benchmark::ClobberMemory();
  }
  if (!ok) {
    state.SkipWithError("non-finite state while timing");
    return;
  }
  state.SetItemsProcessed(state.iterations());
  // CPU time per step and car: an iteration-invariant rate of v is v * iterations / seconds;
  // kInvert turns it into seconds / (v * iterations), so v = cars gives seconds per
  // (step * car). The console prints it with an SI prefix (e.g. "115.2ns"); JSON in seconds.
  state.counters["per_car"] =
      benchmark::Counter(static_cast<double>(cars), benchmark::Counter::kIsIterationInvariantRate |
                                                        benchmark::Counter::kInvert);
  state.counters["nodes"] = static_cast<double>(system->num_nodes());
  state.counters["t_start_s"] = active.start_s;
}

void CoupledStepArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"cars", "epc"});
  for (int epc : {1, 4}) {
    for (int cars : {10, 50, 100, 200, 500, 1000}) b->Args({cars, epc});
  }
}
// With --benchmark_repetitions=N, "min" (besides mean/median/stddev) is the least disturbed
// repetition: the figure to quote on a shared machine.
double Min(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_CoupledStep)
    ->Apply(CoupledStepArgs)
    ->Unit(benchmark::kNanosecond)
    ->ComputeStatistics("min", Min);

void BM_SimulateFullService(benchmark::State& state) {
  const cfg::TrainConfig train = cfg::LoadTrain(kTrain);
  const cfg::Scenario scenario = cfg::LoadScenario(kFullService);
  auto system = std::make_unique<models::AirBrakeSystem>(train.air_brake);
  brake_hil::rt::SimulateOptions options;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto summary = brake_hil::rt::RunScenario(system.get(), scenario, options, nullptr);
    if (summary.model_failed) {
      state.SkipWithError("the model produced a non-finite state");
      return;
    }
    simulated_s += summary.simulated_s;
    wall_s += summary.wall_s;
  }
  state.counters["simulated_s"] = simulated_s / static_cast<double>(state.iterations());
  state.counters["realtime_ratio"] = wall_s > 0.0 ? simulated_s / wall_s : 0.0;
}
// The counter is a ratio, so "max" is the least disturbed repetition.
double Max(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

BENCHMARK(BM_SimulateFullService)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->ComputeStatistics("min", Min)
    ->ComputeStatistics("max", Max);

}  // namespace

BENCHMARK_MAIN();
