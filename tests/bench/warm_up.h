#pragma once

#include <string>

#include "models/air_brake/air_brake_system.h"

namespace brake_hil::bench {

/// The benchmarks' busy state: a charged train given a full-service application at t = 0 and
/// run for at least `min_s` of model time AND until the rear car's valve has left release (the
/// reduction has reached it: relay exhausting, pipe flowing along its length, every CCU
/// applying or lapped). Returns "" or what went wrong (after `max_s`, or a non-finite state).
inline std::string WarmUpFullService(models::AirBrakeSystem* system, double min_s, double max_s) {
  system->SetCharged();
  system->set_handle({models::HandlePosition::kFullService, 0.0});
  const int rear = system->num_cars() - 1;
  while (system->time_s() < min_s || system->car_discrete(rear).mode == models::CcuMode::kRelease) {
    if (system->time_s() >= max_s) return "the rear car never applied during the warm-up";
    if (system->Step() != models::StepStatus::kOk) return "non-finite state during the warm-up";
  }
  return "";
}

}  // namespace brake_hil::bench
