#pragma once

#include <cstdint>

namespace brake_hil::drivers::can {

/// One classic CAN frame as the emulator sees it, independent of <linux/can.h> so codecs and
/// tests build anywhere. Error frames (CAN_ERR_FLAG) come through with is_error set and the
/// kernel's error class bits in `id` (CAN_ERR_MASK part), e.g. CAN_ERR_BUSOFF = 0x40.
struct CanFrame {
  std::uint32_t id{0};      ///< 11-bit or 29-bit identifier, flags stripped
  std::uint8_t dlc{0};      ///< 0..8 data bytes
  bool is_extended{false};  ///< 29-bit identifier (CAN_EFF_FLAG)
  bool is_remote{false};    ///< remote request (CAN_RTR_FLAG)
  bool is_error{false};     ///< error frame (CAN_ERR_FLAG)
  std::uint8_t data[8]{};
  /// Receive time, ns since the Unix epoch (kernel SO_TIMESTAMPNS on SocketCAN; the source's
  /// clock for replayed or generated frames). 0 if unknown.
  std::int64_t rx_time_ns{0};
};

}  // namespace brake_hil::drivers::can
