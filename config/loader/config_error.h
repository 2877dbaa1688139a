#pragma once

#include <stdexcept>
#include <string>

namespace brake_hil::config {

/// A configuration problem: which file, which key (dotted path, e.g. "cars.ccu.aux_volume"),
/// and why. what() is "FILE: KEY: REASON". Thrown at load time only; the executable maps it to
/// exit status 2 before simulating anything.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, std::string reason)
      : std::runtime_error(file + ": " + key + ": " + reason),
        file_(std::move(file)),
        key_(std::move(key)),
        reason_(std::move(reason)) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, key_, reason_;
};

}  // namespace brake_hil::config
