#pragma once

#include <cstdlib>
#include <string>

#include "config/loader/train_config.h"

namespace brake_hil::test {

/// Repository root: $BRAKE_HIL_SOURCE_DIR (set by ctest), else the working directory.
inline std::string SourceDir() {
  const char* s = std::getenv("BRAKE_HIL_SOURCE_DIR");
  return s != nullptr && *s != '\0' ? std::string(s) : std::string(".");
}

/// The shipped freight-100 train, loaded once. Tests take their parameter values from here so
/// that no number is duplicated from config/.
inline const config::TrainConfig& Freight100() {
  static const config::TrainConfig cfg =
      config::LoadTrain(SourceDir() + "/config/trains/freight-100.yaml");
  return cfg;
}

}  // namespace brake_hil::test
