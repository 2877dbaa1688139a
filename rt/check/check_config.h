#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace brake_hil::rt {

/// What `brake-hil check-config` takes a file for.
enum class ConfigKind { kAuto, kTrain, kScenario, kTrack, kCanMap, kDbc };

/// "train", "scenario", "track", "can-map", "dbc" (or "auto"); false if `name` is none of them.
bool ParseConfigKind(const std::string& name, ConfigKind* kind);
const char* ConfigKindName(ConfigKind kind);

/// The kind of a file from its content: `.dbc` is a DBC; a YAML map with `segments` is a track,
/// with `events` or `duration` a scenario, with `command` a CAN map, with `pipe` or `cars` a
/// train. Throws config::ConfigError naming the file if it cannot tell.
ConfigKind DetectConfigKind(const std::string& path);

/// Loads each file with its loader, as `brake-hil run` and `simulate` would (a train builds its
/// air brake and train models; a scenario loads and builds its track), without running
/// anything. Writes one line per file to `out` ("ok  train  FILE: summary" or "error  FILE:
/// reason") and returns the number of files that failed.
int CheckConfigFiles(const std::vector<std::string>& paths, ConfigKind kind, std::ostream& out);

}  // namespace brake_hil::rt
