#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/can/can_source.h"

namespace brake_hil::drivers::can {

/// A CanSource that plays back a fixed list of frames (tests, offline runs of a recorded
/// stand). Each frame's rx_time_ns is its time relative to the start: a frame is due when
/// now_ns >= start_ns + rx_time_ns. Frames are played in time order (the constructor sorts
/// them stably, so frames with equal times keep their order). A returned frame carries its
/// due time, start_ns + rx_time_ns, in rx_time_ns (the loop's own clock).
class ReplaySource final : public CanSource {
 public:
  explicit ReplaySource(std::vector<CanFrame> frames, std::int64_t start_ns = 0);

  /// Copies up to `max` due frames into `out`. No allocation, no syscalls.
  bool frames_on_loop_clock() const noexcept override { return true; }
  int Read(CanFrame* out, int max, std::int64_t now_ns) noexcept override;
  LinkState link_state() const noexcept override { return link_state_; }
  const CanRxCounters& counters() const noexcept override { return counters_; }

  /// Tests use this to present a link fault to the reader.
  void set_link_state(LinkState s) noexcept { link_state_ = s; }
  /// Frames not yet returned.
  std::size_t remaining() const noexcept { return frames_.size() - next_; }
  std::int64_t start_ns() const noexcept { return start_ns_; }
  /// Plays the list again from `start_ns`.
  void Restart(std::int64_t start_ns) noexcept;

 private:
  std::vector<CanFrame> frames_;
  std::size_t next_{0};
  std::int64_t start_ns_{0};
  LinkState link_state_{LinkState::kUp};
  CanRxCounters counters_{};
};

/// Parses one line of `candump` output into a frame. Accepts the log format of `candump -L`
/// / `candump -l`:
///   (1436509052.249713) vcan0 123#11223344          standard data frame
///   (1436509052.249713) vcan0 1F334455#1122         extended (8 hex digits)
///   (1436509052.249713) vcan0 123#R                 remote request (123#R3: with DLC 3)
///   (1436509052.249713) vcan0 20000080#0000000000000000   error frame (CAN_ERR_FLAG set)
/// (data bytes may be separated by '.', an optional trailing R/T direction flag is ignored)
/// and the default screen format, optionally with a `-t a` timestamp:
///   vcan0  310   [8]  84 03 7E 03 78 05 00 00
///   (1436509052.249713)  vcan0  123   [0]  remote request
/// rx_time_ns is the timestamp in ns (0 if the line has none). Returns false and sets `*error`
/// (without the line number) on anything else; CAN FD frames ("##") are rejected.
bool ParseCandumpLine(std::string_view line, CanFrame* out, std::string* error);

/// Reads every line of a candump log (blank lines and lines starting with '#' are skipped).
/// On a bad line returns an empty vector and sets `*error` to "line N: why".
/// Times are absolute (epoch ns); see ToRelativeTimes for ReplaySource.
std::vector<CanFrame> ParseCandumpLog(std::istream& in, std::string* error);

/// Shifts rx_time_ns so that the earliest frame is at 0 (for a ReplaySource).
void ToRelativeTimes(std::vector<CanFrame>* frames);

}  // namespace brake_hil::drivers::can
