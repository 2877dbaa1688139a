#pragma once

#include <string>

namespace brake_hil::config {

/// Where a default configuration file is found, for a path `rel` relative to the config
/// directory (e.g. "trains/freight-100.yaml"). The first that exists of:
///   1. ./config/<rel> (a source checkout as the working directory);
///   2. $BRAKE_HIL_CONFIG_DIR/<rel>;
///   3. <directory of this executable>/../share/brake-hil/config/<rel> (an installed copy:
///      `cmake --install` or the Debian package);
///   4. the source tree the binary was built from (compiled in).
/// If none exists, the last candidate is returned, so the loader's error names a real path.
std::string DefaultConfigPath(const std::string& rel);

/// The installed config directory relative to the executable (candidate 3), or "" if the
/// executable's path cannot be read.
std::string InstalledConfigDir();

}  // namespace brake_hil::config
