#pragma once

// Reader of LCM log files (.lcmlog, as written by lcm-logger or the file:// provider), so
// tests and tools can check a log without LCM's Python bindings (Debian 12 has none).
// Format (LCM docs, log-file-format): each event is a 28-byte big-endian header
//   uint32 sync 0xEDA1DA01, int64 event number, int64 timestamp (us since the Unix epoch),
//   int32 channel length, int32 data length
// followed by the channel name (no terminator) and the payload.

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace brake_hil::drivers::lcm {

struct LogEvent {
  std::int64_t event_number{0};
  std::int64_t utime{0};  ///< when the logger received it, us since the Unix epoch
  std::string channel;
  std::vector<std::uint8_t> data;
  std::uint64_t offset{0};  ///< byte offset of the event's header in the file
};

class LcmLogReader {
 public:
  static constexpr std::uint32_t kSyncWord = 0xEDA1DA01;
  static constexpr int kHeaderBytes = 28;

  enum class Result {
    kEvent,      ///< *event filled
    kEnd,        ///< clean end of file
    kTruncated,  ///< the file ends inside an event (a logger killed mid-write); stop
    kCorrupt,    ///< bad sync word or impossible lengths; stop
  };

  /// Reads from `in` (opened in binary mode), which must outlive the reader.
  explicit LcmLogReader(std::istream& in) : in_(in) {}

  /// Reads the next event. On kTruncated/kCorrupt sets `*error` with the byte offset.
  Result Next(LogEvent* event, std::string* error);

 private:
  std::istream& in_;
  std::uint64_t offset_{0};
};

}  // namespace brake_hil::drivers::lcm
