#pragma once

#include <string>

#include "config/loader/config_error.h"
#include "models/train/track.h"

namespace brake_hil::config {

/// Loads and validates a track file (config/tracks/*.yaml; format in config/README.md, "Track
/// files"). Throws ConfigError(file, key, reason) on an unknown, duplicate or missing key, a
/// wrong unit, a value out of range, unparsable YAML or an unreadable file; a segment the
/// models refuse (models::Track throws) is reported under its key, e.g. "segments[3]".
models::TrackParams LoadTrack(const std::string& path);

}  // namespace brake_hil::config
