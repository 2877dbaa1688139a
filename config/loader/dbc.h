#pragma once

// A minimal reader of Vector DBC files (CAN databases), enough for config/can/brake-stand.dbc
// and similar files written by cantools, SavvyCAN or CANdb++: messages (BO_), signals (SG_,
// Intel and Motorola byte order, unsigned and signed, 1..64 bits), comments (CM_), value
// tables (VAL_) and the GenMsgCycleTime attribute (BA_). Other sections are skipped.
// Multiplexed signals, float signals (SIG_VALTYPE_) and CAN FD lengths are rejected.
// Start-up and tool code only (it allocates and throws); DecodeSignal/EncodeSignal are pure.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/loader/config_error.h"

namespace brake_hil::config {

/// One signal (SG_) of a message.
struct DbcSignal {
  std::string name;
  /// Start bit as written in the file. Intel (@1): the least significant bit, numbered
  /// byte * 8 + bit (bit 0 = LSB of the byte). Motorola (@0): the most significant bit, same
  /// numbering ("sawtooth").
  int start_bit{0};
  int length{0};             ///< bits, 1..64
  bool little_endian{true};  ///< @1 (Intel); false = @0 (Motorola, big-endian)
  bool is_signed{false};     ///< '-': two's complement
  double factor{1.0};        ///< physical = raw * factor + offset
  double offset{0.0};
  double minimum{0.0};  ///< [min|max] as written (informative; not enforced by the decoder)
  double maximum{0.0};
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;  ///< CM_ SG_
  /// VAL_ entries (raw value, description), in file order.
  std::vector<std::pair<std::int64_t, std::string>> value_names;
  int line{0};  ///< line of the SG_ in the file

  /// The VAL_ description of a raw value, or nullptr.
  const std::string* ValueName(std::int64_t raw) const;
};

/// One message (BO_).
struct DbcMessage {
  std::uint32_t id{0};      ///< identifier without the extended flag (bit 31 in the file)
  bool is_extended{false};  ///< 29-bit identifier
  std::string name;
  int dlc{0};               ///< 0..8
  std::string transmitter;  ///< "Vector__XXX" if none
  std::vector<DbcSignal> signals;
  std::string comment;   ///< CM_ BO_
  int cycle_time_ms{0};  ///< BA_ "GenMsgCycleTime" (0 = not given)
  int line{0};

  const DbcSignal* FindSignal(std::string_view signal_name) const;
};

struct DbcDatabase {
  std::string file;
  std::string version;               ///< VERSION "..."
  std::string comment;               ///< CM_ "..." (database comment)
  std::vector<std::string> nodes;    ///< BU_
  std::vector<DbcMessage> messages;  ///< file order; identifiers are unique

  const DbcMessage* FindMessage(std::uint32_t id, bool is_extended = false) const;
  const DbcMessage* FindMessageByName(std::string_view message_name) const;
};

/// Reads and parses a DBC file. Throws ConfigError(path, "(file)", ...) if it cannot be read
/// and ConfigError(path, "line N", why) for malformed or unsupported content (an unknown
/// keyword, a bad number, a signal that does not fit its message, a duplicate identifier or
/// signal name, a comment, attribute or value table naming an unknown message or signal, a
/// multiplexed or float signal).
DbcDatabase LoadDbc(const std::string& path);

/// Same on text already in memory; `file` is used in error messages.
DbcDatabase ParseDbc(std::string_view text, const std::string& file);

/// The signal's raw bits (unsigned, right-aligned) from 8 data bytes.
std::uint64_t ExtractRaw(const DbcSignal& signal, const std::uint8_t data[8]) noexcept;
/// The raw bits as an integer: sign-extended for signed signals.
std::int64_t RawToInteger(const DbcSignal& signal, std::uint64_t raw) noexcept;
/// Physical value: RawToInteger(ExtractRaw(...)) * factor + offset.
double DecodeSignal(const DbcSignal& signal, const std::uint8_t data[8]) noexcept;

/// The raw bits for a physical value: (physical - offset) / factor rounded to the nearest
/// integer (halves away from zero) and clamped to what `length` bits hold (two's complement for
/// signed signals, then masked to `length` bits). NaN gives raw 0.
std::uint64_t PhysicalToRaw(const DbcSignal& signal, double physical) noexcept;
/// Writes `raw` (masked to the signal's length) into the signal's bits, leaving other bits.
void InsertRaw(const DbcSignal& signal, std::uint64_t raw, std::uint8_t data[8]) noexcept;
/// InsertRaw(signal, PhysicalToRaw(signal, physical), data).
void EncodeSignal(const DbcSignal& signal, double physical, std::uint8_t data[8]) noexcept;

/// The bits the signal occupies, as a mask over the frame's data read as a little-endian
/// uint64 (bit b of byte i is bit i * 8 + b), for either byte order.
std::uint64_t SignalBitMask(const DbcSignal& signal) noexcept;

}  // namespace brake_hil::config
