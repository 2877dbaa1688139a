#include "drivers/lcm/lcm_log_reader.h"

#include <cstdio>

namespace brake_hil::drivers::lcm {
namespace {

constexpr std::int64_t kMaxChannelBytes = 63;    // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr std::int64_t kMaxDataBytes = 1 << 28;  // LCM_MAX_MESSAGE_SIZE

std::uint64_t BigEndian(const unsigned char* bytes, int n) {
  std::uint64_t value = 0;
  for (int i = 0; i < n; ++i) value = (value << 8) | bytes[i];
  return value;
}

std::string Hex(std::uint64_t value) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "0x%08llX", static_cast<unsigned long long>(value));
  return buffer;
}

}  // namespace

LcmLogReader::Result LcmLogReader::Next(LogEvent* event, std::string* error) {
  unsigned char header[kHeaderBytes];
  in_.read(reinterpret_cast<char*>(header), kHeaderBytes);
  const std::streamsize got = in_.gcount();
  if (got == 0) return Result::kEnd;
  const std::string where = "event at byte " + std::to_string(offset_);
  if (got < kHeaderBytes) {
    *error =
        where + ": file ends inside the 28-byte event header (" + std::to_string(got) + " bytes)";
    return Result::kTruncated;
  }
  const std::uint64_t sync = BigEndian(header, 4);
  if (sync != kSyncWord) {
    *error = where + ": sync word " + Hex(sync) +
             ", expected 0xEDA1DA01 (not an LCM log, or "
             "corrupt)";
    return Result::kCorrupt;
  }
  const auto channel_length = static_cast<std::int32_t>(BigEndian(header + 20, 4));
  const auto data_length = static_cast<std::int32_t>(BigEndian(header + 24, 4));
  if (channel_length <= 0 || channel_length > kMaxChannelBytes || data_length < 0 ||
      data_length > kMaxDataBytes) {
    *error = where + ": impossible lengths (channel " + std::to_string(channel_length) +
             " bytes, data " + std::to_string(data_length) + " bytes)";
    return Result::kCorrupt;
  }
  event->offset = offset_;
  event->event_number = static_cast<std::int64_t>(BigEndian(header + 4, 8));
  event->utime = static_cast<std::int64_t>(BigEndian(header + 12, 8));
  event->channel.resize(static_cast<std::size_t>(channel_length));
  event->data.resize(static_cast<std::size_t>(data_length));
  in_.read(event->channel.data(), channel_length);
  bool complete = in_.gcount() == channel_length;
  if (complete && data_length > 0) {
    in_.read(reinterpret_cast<char*>(event->data.data()), data_length);
    complete = in_.gcount() == data_length;
  }
  if (!complete) {
    *error = where + " (" + event->channel + "): file ends inside the event";
    return Result::kTruncated;
  }
  offset_ += static_cast<std::uint64_t>(kHeaderBytes) + static_cast<std::uint64_t>(channel_length) +
             static_cast<std::uint64_t>(data_length);
  return Result::kEvent;
}

}  // namespace brake_hil::drivers::lcm
