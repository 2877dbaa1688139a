#pragma once

// The config tests' one way to expect a loader error: every loader throws
// config::ConfigError(file, key, reason), and a test checks all three (and the message the
// user sees, "FILE: KEY: REASON").

#include <gtest/gtest.h>

#include <string>

#include "config/loader/config_error.h"

namespace brake_hil::test {

/// Runs `load(path)` expecting a ConfigError and returns it (a test failure if none).
template <typename Load>
config::ConfigError LoadErrorOf(Load load, const std::string& path) {
  try {
    (void)load(path);
  } catch (const config::ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError loading " << path;
  return config::ConfigError("", "", "");
}

/// The error names `path` and `key`, its reason contains `reason_part`, and what() is
/// "FILE: KEY: REASON".
template <typename Load>
void ExpectConfigError(Load load, const std::string& path, const std::string& key,
                       const std::string& reason_part) {
  const config::ConfigError e = LoadErrorOf(load, path);
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.key(), key);
  EXPECT_NE(e.reason().find(reason_part), std::string::npos) << "reason: " << e.reason();
  EXPECT_EQ(std::string(e.what()), e.file() + ": " + e.key() + ": " + e.reason());
}

}  // namespace brake_hil::test
