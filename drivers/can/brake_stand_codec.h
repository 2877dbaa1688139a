#pragma once

// Codec of the brake stand <-> emulator CAN interface. The source of truth is
// config/can/brake-stand.dbc; tests/drivers/can/dbc_agreement_test.cc checks that this codec
// and the DBC agree bit for bit. Pure functions: no I/O, no allocation, real-time safe.

#include <cstddef>
#include <cstdint>

#include "drivers/can/can_frame.h"

namespace brake_hil::drivers::can {

/// Default identifiers and periods (config/can/can-map.yaml may override them).
inline constexpr std::uint32_t kDefaultCommandId = 0x210;  ///< stand -> emulator, 20 ms
inline constexpr std::uint32_t kDefaultGaugesId = 0x310;   ///< emulator -> stand, 50 ms
inline constexpr std::uint32_t kDefaultStatusId = 0x311;   ///< emulator -> stand, 50 ms

/// Automatic brake handle positions on the wire; the values equal models::HandlePosition.
inline constexpr std::uint8_t kHandleRelease = 0;
inline constexpr std::uint8_t kHandleMinimumReduction = 1;
inline constexpr std::uint8_t kHandleServiceZone = 2;
inline constexpr std::uint8_t kHandleFullService = 3;
inline constexpr std::uint8_t kHandleSuppression = 4;
inline constexpr std::uint8_t kHandleHandleOff = 5;
inline constexpr std::uint8_t kHandleEmergency = 6;
inline constexpr std::uint8_t kHandleMax = 6;

/// STAND_COMMAND, decoded. Fractions are 0..1 (0.5 % per bit on the wire).
struct StandCommand {
  std::uint8_t handle{kHandleRelease};
  double service_fraction{0.0};      ///< position in the service zone (used in kServiceZone)
  double independent_fraction{0.0};  ///< independent brake handle, 0 = release, 1 = full
  bool bail_off{false};              ///< independent handle depressed (bail off)
  std::uint8_t counter{0};           ///< 4-bit alive counter, 0..15
};

/// EMULATOR_GAUGES (psi gauge, 0.1 psi per bit).
struct Gauges {
  double er_psig{0.0};
  double bp_psig{0.0};
  double mr_psig{0.0};
  double loco_bc_psig{0.0};
};

/// EMULATOR_STATUS.
struct EmulatorStatus {
  double flow_cfm{0.0};  ///< brake-pipe flow indicator: air into the pipe, standard ft3/min
  bool penalty_active{false};
  bool stand_timeout{false};
  bool deadline_fault{false};
  bool emergency{false};  ///< the valve is in emergency (handle or penalty)
  std::uint8_t counter{0};
};

enum class RejectReason : std::uint8_t {
  kNone = 0,
  kWrongId,          ///< not the expected identifier (or extended/remote/error frame)
  kWrongLength,      ///< DLC != 8
  kBadCrc,           ///< CRC-8 SAE J1850 over bytes 0..6 does not match byte 7
  kOutOfRange,       ///< a field outside its documented range (or reserved bits set)
  kRepeatedCounter,  ///< alive counter equals the previous one
  kSkippedCounter,   ///< alive counter is not previous + 1 (mod 16)
};
const char* RejectReasonName(RejectReason r) noexcept;

/// CRC-8 SAE J1850: polynomial 0x1D, initial value 0xFF, final XOR 0xFF, no reflection
/// (check value of "123456789" is 0x4B).
std::uint8_t Crc8J1850(const std::uint8_t* data, std::size_t n) noexcept;

/// Encodes with CRC; fractions are rounded to the nearest 0.5 %. DLC 8.
void EncodeCommand(const StandCommand& cmd, std::uint32_t id, CanFrame* out) noexcept;
/// Checks id, DLC, CRC and ranges (not the counter sequence: see AliveCounterCheck). On
/// kNone fills `out`.
RejectReason DecodeCommand(const CanFrame& frame, std::uint32_t id, StandCommand* out) noexcept;

/// Alive-counter supervision: a frame is accepted only if its counter is exactly the previous
/// CRC-valid frame's counter + 1 (mod 16). The first frame after construction or Reset() only
/// sets the reference and is reported as kSkippedCounter (it cannot be verified).
class AliveCounterCheck {
 public:
  RejectReason Check(std::uint8_t counter) noexcept;
  void Reset() noexcept { has_last_ = false; }

 private:
  bool has_last_{false};
  std::uint8_t last_{0};
};

void EncodeGauges(const Gauges& g, std::uint32_t id, CanFrame* out) noexcept;
RejectReason DecodeGauges(const CanFrame& frame, std::uint32_t id, Gauges* out) noexcept;
void EncodeStatus(const EmulatorStatus& s, std::uint32_t id, CanFrame* out) noexcept;
RejectReason DecodeStatus(const CanFrame& frame, std::uint32_t id, EmulatorStatus* out) noexcept;

}  // namespace brake_hil::drivers::can
