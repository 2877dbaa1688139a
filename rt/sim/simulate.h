#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "config/loader/scenario.h"
#include "config/loader/train_config.h"
#include "models/air_brake/air_brake_system.h"

namespace brake_hil::rt {

/// What `brake-hil simulate` measured.
struct SimulateSummary {
  double simulated_s{0.0};
  double wall_s{0.0};
  double realtime_ratio{0.0};
  std::int64_t steps{0};
  /// First time the rear car's pipe was 5 psi below the feed valve setting; < 0 if never.
  double rear_5psi_drop_s{-1.0};
  /// Time of the first handle event that is not release; < 0 if none.
  double first_application_s{-1.0};
  /// First time the rear car's valve went to emergency; < 0 if never.
  double rear_emergency_s{-1.0};
  int cars_in_emergency{0};  ///< cars that went to emergency at any time
  int cars_applied{0};       ///< cars with cylinder > 3 psig at the end
  double bc_min_end_kpag{0.0};
  double bc_max_end_kpag{0.0};
  bool model_failed{false};  ///< a step produced a non-finite state (run stopped there)
};

/// Options for RunScenario.
struct SimulateOptions {
  double every_s{0.1};  ///< CSV row period; a whole number of model steps
};

/// Number of model steps per CSV row, or throws config::ConfigError(key "--every") if `every_s`
/// is not a positive whole multiple of the step.
std::int64_t StepsPerRow(double every_s, double step_s);

/// Runs `scenario` on a fully charged `system` (SetCharged() is called) with the same models
/// and integrator as the real-time loop, as fast as possible, writing CSV rows to `csv` (may
/// be nullptr). Columns: t_s, handle, er_kpag, bp_head_kpag, flow_kg_s, then per car i from 1
/// bp_car{i}_kpag, ar_car{i}_kpag, er_car{i}_kpag, bc_car{i}_kpag.
SimulateSummary RunScenario(models::AirBrakeSystem* system, const config::Scenario& scenario,
                            const SimulateOptions& options, std::ostream* csv);

/// The CSV header line (without newline) for `num_cars` cars.
std::string CsvHeader(int num_cars);

}  // namespace brake_hil::rt
