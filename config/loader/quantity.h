#pragma once

// Internal helpers of the config loaders: physical quantities written as "NUMBER UNIT" and a
// strict reader for YAML maps. Not part of the public API (train_config.h and scenario.h keep
// yaml-cpp out); only loader/*.cc and the config tests include this header.

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "config/loader/config_error.h"

namespace brake_hil::config {

/// What a YAML key measures. Every dimension but kDimensionless needs a unit.
enum class Dimension {
  kDimensionless,
  kLength,         ///< m, cm, mm, in, ft -> m
  kArea,           ///< m2, cm2, mm2, in2 -> m^2
  kVolume,         ///< m3, L, cm3, in3, ft3 -> m^3
  kPressure,       ///< Pa, kPa, MPa, bar, psi -> Pa (a scale only: gauge/absolute is the caller's)
  kForce,          ///< N, kN, lbf -> N
  kSpringRate,     ///< N/m, N/mm, lbf/in -> N/m
  kTemperature,    ///< degC, K, degF -> K (absolute temperature)
  kTime,           ///< s, ms, min -> s
  kPressureRate,   ///< Pa/s, kPa/s, psi/s, psi/min, bar/min -> Pa/s
  kMass,           ///< kg, t (metric tonne), lb, ton (short ton, 2000 lb) -> kg
  kSpeed,          ///< m/s, km/h, mph -> m/s
  kAngle,          ///< rad, deg -> rad
  kPower,          ///< W, kW, MW, hp (mechanical, 550 ft lbf/s) -> W
  kPercent,        ///< % -> fraction (1 % = 0.01): grades, ratios given in percent
  kInertia,        ///< kg m2 -> kg m^2
  kLinearDrag,     ///< N/(m/s), lbf/mph -> N s/m (Davis B)
  kQuadraticDrag,  ///< N/(m/s)2, lbf/mph2 -> N s^2/m^2 (Davis C)
  kAcceleration,   ///< m/s2 -> m/s^2
};

/// "length", "pressure rate", ...
const char* DimensionName(Dimension d);
/// The accepted units, comma separated: "m, cm, mm, in, ft". Empty for kDimensionless.
std::string DimensionUnits(Dimension d);

/// Parses "NUMBER UNIT" (one or more spaces between; the unit is case-sensitive) and returns
/// the value in SI (see Dimension). For kDimensionless the text must be a plain number.
/// Throws ConfigError(file, key, reason) for a non-number, a missing unit, an unknown unit, a
/// unit of another dimension, or a non-finite value.
double ParseQuantityText(std::string_view text, Dimension dim, const std::string& file,
                         const std::string& key);

/// Same for a YAML node, which must be a scalar.
double ParseQuantity(const YAML::Node& node, Dimension dim, const std::string& file,
                     const std::string& key);

/// Parses a plain integer ("100"; no fraction, no unit).
int ParseIntegerText(std::string_view text, const std::string& file, const std::string& key);

/// Formats a double compactly ("%.6g") for error messages.
std::string FormatNumber(double v);

/// Reads the whole file and parses it as YAML. Throws ConfigError(path, "(file)", ...) if the
/// file cannot be read and ConfigError(path, "(yaml)", "malformed YAML at line L, column C: ...")
/// if it does not parse.
/// The whole file as text; throws ConfigError(path, "(file)", why) if it cannot be read.
std::string ReadConfigFile(const std::string& path);
YAML::Node LoadYamlFile(const std::string& path);

/// Strict view of one YAML map at a dotted key path ("" for the document root).
/// The constructor rejects a non-map node, duplicate keys, and every key not in `allowed`
/// (ConfigError with the offending key's full path). Getters throw on a missing key and name
/// the full path ("cars.ccu.aux_volume").
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string file, std::string path,
            const std::vector<std::string>& allowed);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  /// Full dotted path of a key of this map.
  std::string KeyPath(const std::string& key) const;

  bool Has(const std::string& key) const;
  /// The node of a required key (throws "missing required key" when absent).
  YAML::Node Node(const std::string& key) const;

  double Quantity(const std::string& key, Dimension dim) const;
  double Number(const std::string& key) const;  ///< plain number, no unit
  int Integer(const std::string& key) const;
  bool Bool(const std::string& key) const;           ///< exactly true or false
  std::string String(const std::string& key) const;  ///< non-empty scalar string
  std::optional<std::string> OptionalString(const std::string& key) const;
  /// A sub-map reader for key (which must be a map).
  MapReader Map(const std::string& key, const std::vector<std::string>& allowed) const;

  /// An orifice or diaphragm given either as `area_key` (area) or as `diameter_key` (length,
  /// area = pi d^2 / 4): exactly one of the two must be present. Returns m^2.
  double AreaOrDiameter(const std::string& area_key, const std::string& diameter_key) const;

  /// Throws ConfigError(file, KeyPath(key), reason).
  [[noreturn]] void Fail(const std::string& key, const std::string& reason) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> keys_;
};

/// Records the keys every MapReader allows, by map path, while it is alive on this thread
/// (the config reference test: every key the loader accepts must be documented). Paths have
/// sequence indices removed: "segments[3]" -> "segments[]". Start-up only; not for the
/// real-time path.
class KeyRecorder {
 public:
  KeyRecorder();
  ~KeyRecorder();
  KeyRecorder(const KeyRecorder&) = delete;
  KeyRecorder& operator=(const KeyRecorder&) = delete;

  /// Full key paths ("cars.ccu.aux_volume") of every allowed key of every map read so far.
  const std::set<std::string>& keys() const { return keys_; }
  /// Called by MapReader.
  void Record(const std::string& path, const std::vector<std::string>& allowed);
  /// The recorder active on this thread, or null.
  static KeyRecorder* Active();

 private:
  std::set<std::string> keys_;
  KeyRecorder* previous_{nullptr};
};

/// Full dotted path of element `index` of the sequence at `path`: "events[2]".
std::string IndexPath(const std::string& path, std::size_t index);

}  // namespace brake_hil::config
