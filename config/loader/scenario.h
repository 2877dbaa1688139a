#pragma once

#include <string>
#include <vector>

#include "config/loader/config_error.h"
#include "models/valve_26c/valve_26c.h"

namespace brake_hil::config {

/// A handle move at a time.
struct ScenarioEvent {
  double t_s{0.0};
  models::HandleCommand handle{};
};

/// A scenario from config/scenarios/*.yaml. Every scenario starts from a fully charged train
/// with the handle in release at t = 0.
struct Scenario {
  std::string name;
  std::string file;
  double duration_s{0.0};
  std::vector<ScenarioEvent> events;  ///< sorted by time, strictly increasing
};

/// Throws ConfigError on unknown/missing keys, bad units, unknown handle names, events out of
/// order or after the end.
Scenario LoadScenario(const std::string& path);

/// Handle command in force at time t (release before the first event).
models::HandleCommand HandleAt(const Scenario& s, double t_s);

/// Canonical YAML/CSV names of handle positions: release, minimum_reduction, service_zone,
/// full_service, suppression, handle_off, emergency.
const char* HandleName(models::HandlePosition p);
/// Parses a handle name; returns false if unknown.
bool ParseHandleName(const std::string& name, models::HandlePosition* out);

}  // namespace brake_hil::config
