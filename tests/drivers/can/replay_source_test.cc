#include "drivers/can/replay_source.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/test_utilities/malloc_counter.h"

namespace brake_hil::drivers::can {
namespace {

CanFrame At(std::int64_t t_ns, std::uint32_t id, std::uint8_t first_byte = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = 1;
  f.data[0] = first_byte;
  f.rx_time_ns = t_ns;
  return f;
}

// ------------------------------------------------------------------------------------------
// ReplaySource.

TEST(ReplaySource, ReturnsFramesWhenDueRelativeToStart) {
  const std::int64_t start = 5'000'000'000;
  ReplaySource src({At(0, 0x100), At(20'000'000, 0x101), At(40'000'000, 0x102)}, start);
  CanFrame out[4];
  EXPECT_EQ(src.Read(out, 4, start - 1), 0);  // nothing before the start
  ASSERT_EQ(src.Read(out, 4, start), 1);      // the frame at 0 is due at the start
  EXPECT_EQ(out[0].id, 0x100u);
  EXPECT_EQ(out[0].rx_time_ns, start);  // the due time, on the reader's clock
  EXPECT_EQ(src.Read(out, 4, start + 19'999'999), 0);
  ASSERT_EQ(src.Read(out, 4, start + 20'000'000), 1);  // due exactly at its time
  EXPECT_EQ(out[0].id, 0x101u);
  EXPECT_EQ(out[0].rx_time_ns, start + 20'000'000);
  EXPECT_EQ(src.remaining(), 1u);
  ASSERT_EQ(src.Read(out, 4, start + 1'000'000'000), 1);
  EXPECT_EQ(out[0].id, 0x102u);
  EXPECT_EQ(src.Read(out, 4, start + 2'000'000'000), 0);
  EXPECT_EQ(src.remaining(), 0u);
  EXPECT_EQ(src.counters().frames, 3u);
  EXPECT_EQ(src.link_state(), LinkState::kUp);
}

TEST(ReplaySource, ReadHonoursMaxAndKeepsTheRest) {
  std::vector<CanFrame> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(At(i, 0x200, static_cast<std::uint8_t>(i)));
  ReplaySource src(frames);
  CanFrame out[3];
  int total = 0;
  int reads = 0;
  while (int n = src.Read(out, 3, 100)) {
    ASSERT_LE(n, 3);
    for (int i = 0; i < n; ++i) EXPECT_EQ(out[i].data[0], total + i);
    total += n;
    ++reads;
  }
  EXPECT_EQ(total, 10);
  EXPECT_EQ(reads, 4);  // 3 + 3 + 3 + 1
}

TEST(ReplaySource, SortsByTimeStably) {
  ReplaySource src({At(30, 0x3), At(10, 0x1), At(20, 0x2), At(10, 0x11)});
  CanFrame out[4];
  ASSERT_EQ(src.Read(out, 4, 100), 4);
  EXPECT_EQ(out[0].id, 0x1u);
  EXPECT_EQ(out[1].id, 0x11u);  // same time as 0x1, listed after it
  EXPECT_EQ(out[2].id, 0x2u);
  EXPECT_EQ(out[3].id, 0x3u);
}

TEST(ReplaySource, CountsErrorFramesApartAndRestarts) {
  CanFrame err = At(5, 0x40);
  err.is_error = true;
  ReplaySource src({At(0, 0x1), err});
  src.set_link_state(LinkState::kBusOff);
  EXPECT_EQ(src.link_state(), LinkState::kBusOff);
  CanFrame out[2];
  ASSERT_EQ(src.Read(out, 2, 10), 2);
  EXPECT_TRUE(out[1].is_error);
  EXPECT_EQ(src.counters().frames, 1u);
  EXPECT_EQ(src.counters().error_frames, 1u);
  src.Restart(1000);
  EXPECT_EQ(src.Read(out, 2, 999), 0);
  EXPECT_EQ(src.Read(out, 2, 1005), 2);
  EXPECT_EQ(out[0].rx_time_ns, 1000);
}

TEST(ReplaySource, ReadDoesNotAllocate) {
  std::vector<CanFrame> frames;
  for (int i = 0; i < 100; ++i) frames.push_back(At(i * 1000, 0x210));
  ReplaySource src(frames);
  CanFrame out[8];
  test::MallocCounter mc;
  int total = 0;
  for (std::int64_t t = 0; t < 200'000; t += 1000) total += src.Read(out, 8, t);
  EXPECT_EQ(mc.count(), 0);
  EXPECT_EQ(total, 100);
}

// ------------------------------------------------------------------------------------------
// candump parsing.

TEST(ParseCandumpLine, LogFormat) {
  CanFrame f;
  std::string err;
  ASSERT_TRUE(ParseCandumpLine("(1436509052.249713) vcan0 123#11223344", &f, &err)) << err;
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.dlc, 4);
  EXPECT_FALSE(f.is_extended || f.is_remote || f.is_error);
  EXPECT_EQ(f.data[0], 0x11);
  EXPECT_EQ(f.data[3], 0x44);
  EXPECT_EQ(f.data[4], 0x00);
  EXPECT_EQ(f.rx_time_ns, 1436509052249713000);

  ASSERT_TRUE(ParseCandumpLine("(0.5) can0 1F334455#aabb.cc", &f, &err)) << err;
  EXPECT_TRUE(f.is_extended);
  EXPECT_EQ(f.id, 0x1F334455u);
  EXPECT_EQ(f.dlc, 3);
  EXPECT_EQ(f.data[2], 0xCC);
  EXPECT_EQ(f.rx_time_ns, 500'000'000);

  ASSERT_TRUE(ParseCandumpLine("(1.000000001) vcan0 210#", &f, &err)) << err;
  EXPECT_EQ(f.dlc, 0);
  EXPECT_EQ(f.rx_time_ns, 1'000'000'001);

  ASSERT_TRUE(ParseCandumpLine("(1.0) vcan0 123#R", &f, &err)) << err;
  EXPECT_TRUE(f.is_remote);
  EXPECT_EQ(f.dlc, 0);
  ASSERT_TRUE(ParseCandumpLine("(1.0) vcan0 123#R5", &f, &err)) << err;
  EXPECT_TRUE(f.is_remote);
  EXPECT_EQ(f.dlc, 5);

  // Error frame: CAN_ERR_FLAG (0x20000000) | CAN_ERR_BUSOFF (0x40).
  ASSERT_TRUE(ParseCandumpLine("(1.0) vcan0 20000040#0000000000000000", &f, &err)) << err;
  EXPECT_TRUE(f.is_error);
  EXPECT_FALSE(f.is_extended);
  EXPECT_EQ(f.id, 0x40u);
  EXPECT_EQ(f.dlc, 8);

  // Direction flag of candump -x.
  ASSERT_TRUE(ParseCandumpLine("(1.0) vcan0 310#00 R", &f, &err)) << err;
}

TEST(ParseCandumpLine, ScreenFormat) {
  CanFrame f;
  std::string err;
  ASSERT_TRUE(ParseCandumpLine("  vcan0  310   [8]  84 03 7E 03 78 05 00 00", &f, &err)) << err;
  EXPECT_EQ(f.id, 0x310u);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[0], 0x84);
  EXPECT_EQ(f.data[7], 0x00);
  EXPECT_EQ(f.rx_time_ns, 0);  // no timestamp

  ASSERT_TRUE(ParseCandumpLine(" (1436509052.249713)  vcan0  12345678   [2]  01 02", &f, &err))
      << err;
  EXPECT_TRUE(f.is_extended);
  EXPECT_EQ(f.rx_time_ns, 1436509052249713000);

  ASSERT_TRUE(ParseCandumpLine("  vcan0  123   [0]  remote request", &f, &err)) << err;
  EXPECT_TRUE(f.is_remote);
  ASSERT_TRUE(ParseCandumpLine("  vcan0  123   [0] ", &f, &err)) << err;
  EXPECT_EQ(f.dlc, 0);
  ASSERT_TRUE(ParseCandumpLine("  vcan0  123   [2]  41 42   'AB'", &f, &err)) << err;
  ASSERT_TRUE(
      ParseCandumpLine("  can0  20000004   [8]  00 10 00 00 00 00 00 00   ERRORFRAME", &f, &err))
      << err;
  EXPECT_TRUE(f.is_error);
  EXPECT_EQ(f.id, 0x4u);
}

TEST(ParseCandumpLine, RejectsBadLinesWithAReason) {
  const struct {
    const char* line;
    const char* reason_part;
  } cases[] = {
      {"", "expected"},
      {"(1.0) vcan0", "expected"},
      {"(1.x) vcan0 123#00", "bad timestamp"},
      {"(1.0 vcan0 123#00", "bad timestamp"},
      {"(1.0) vcan0 12#00", "bad identifier"},
      {"(1.0) vcan0 1234#00", "bad identifier"},
      {"(1.0) vcan0 800#00", "above 7FF"},
      {"(1.0) vcan0 G23#00", "bad identifier"},
      {"(1.0) vcan0 C0000000#00", "flag bits"},
      {"(1.0) vcan0 123#112", "bad data"},
      {"(1.0) vcan0 123#1Z", "bad data"},
      {"(1.0) vcan0 123#112233445566778899", "more than 8"},
      {"(1.0) vcan0 123##311223344", "CAN FD"},
      {"(1.0) vcan0 123#R9", "remote"},
      {"(1.0) vcan0 123#00 extra", "unexpected"},
      {"vcan0 123 [9] 00", "bad length"},
      {"vcan0 123 [2] 00", "expected 2 data bytes"},
      {"vcan0 123 [1] 00 junk", "unexpected"},
  };
  for (const auto& c : cases) {
    CanFrame f;
    std::string err;
    EXPECT_FALSE(ParseCandumpLine(c.line, &f, &err)) << c.line;
    EXPECT_NE(err.find(c.reason_part), std::string::npos) << c.line << " -> " << err;
  }
}

TEST(ParseCandumpLog, ReadsAllLinesAndNamesTheBadLine) {
  std::istringstream good(
      "(1436509052.249713) vcan0 210#0200C80000000301\n"
      "\n"
      "# a comment\n"
      "(1436509052.269713) vcan0 310#8403840378050000\n");
  std::string err = "stale";
  const std::vector<CanFrame> frames = ParseCandumpLog(good, &err);
  EXPECT_EQ(err, "");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, 0x210u);
  EXPECT_EQ(frames[1].id, 0x310u);
  EXPECT_EQ(frames[1].rx_time_ns - frames[0].rx_time_ns, 20'000'000);

  std::istringstream bad(
      "(1.0) vcan0 210#00\n"
      "(1.1) vcan0 210#00\n"
      "(1.2) vcan0 21#00\n");
  EXPECT_TRUE(ParseCandumpLog(bad, &err).empty());
  EXPECT_EQ(err.rfind("line 3: ", 0), 0u) << err;
}

TEST(ToRelativeTimes, EarliestFrameAtZero) {
  std::vector<CanFrame> frames = {At(1'000'000'050, 1), At(1'000'000'000, 2), At(1'020'000'000, 3)};
  ToRelativeTimes(&frames);
  EXPECT_EQ(frames[0].rx_time_ns, 50);
  EXPECT_EQ(frames[1].rx_time_ns, 0);
  EXPECT_EQ(frames[2].rx_time_ns, 20'000'000);
}

TEST(ParseCandumpLog, FeedsAReplaySource) {
  std::istringstream log(
      "(100.000000) vcan0 210#01\n"
      "(100.020000) vcan0 210#02\n"
      "(100.040000) vcan0 210#03\n");
  std::string err;
  std::vector<CanFrame> frames = ParseCandumpLog(log, &err);
  ASSERT_EQ(err, "");
  ToRelativeTimes(&frames);
  ReplaySource src(frames, 7'000'000);
  CanFrame out[4];
  EXPECT_EQ(src.Read(out, 4, 7'000'000 + 25'000'000), 2);  // the 0 and 20 ms frames
  EXPECT_EQ(out[1].data[0], 0x02);
  EXPECT_EQ(src.Read(out, 4, 7'000'000 + 40'000'000), 1);
  EXPECT_EQ(out[0].data[0], 0x03);
}

}  // namespace
}  // namespace brake_hil::drivers::can
