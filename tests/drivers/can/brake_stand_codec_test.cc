#include "drivers/can/brake_stand_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <vector>

#include "tests/test_utilities/malloc_counter.h"

namespace brake_hil::drivers::can {
namespace {

std::uint8_t Crc(std::initializer_list<std::uint8_t> bytes) {
  const std::vector<std::uint8_t> v(bytes);
  return Crc8J1850(v.data(), v.size());
}

// ------------------------------------------------------------------------------------------
// CRC-8 SAE J1850.

TEST(Crc8J1850, CheckValue) {
  // The catalogue check value of CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, xorout 0xFF).
  const char* s = "123456789";
  EXPECT_EQ(Crc8J1850(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)), 0x4B);
}

TEST(Crc8J1850, AutosarVectors) {
  // AUTOSAR SWS CRC Library, "8-bit SAE J1850 CRC Calculation" check values.
  EXPECT_EQ(Crc({0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(Crc({0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(Crc({0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(Crc({0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(Crc({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0xCB);
  EXPECT_EQ(Crc({0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(Crc({0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8J1850, EmptyInputIsInitXorOut) {
  // No data: 0xFF ^ 0xFF.
  EXPECT_EQ(Crc8J1850(nullptr, 0), 0x00);
}

TEST(Crc8J1850, DetectsEverySingleBitFlip) {
  // A CRC with a polynomial with more than one term detects all single-bit errors.
  std::uint8_t d[7] = {0x03, 0x64, 0x20, 0x01, 0x00, 0x00, 0x07};
  const std::uint8_t ref = Crc8J1850(d, 7);
  for (int byte = 0; byte < 7; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      d[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_NE(Crc8J1850(d, 7), ref) << "byte " << byte << " bit " << bit;
      d[byte] ^= static_cast<std::uint8_t>(1u << bit);
    }
  }
}

// ------------------------------------------------------------------------------------------
// STAND_COMMAND.

TEST(StandCommand, EncodeLayout) {
  StandCommand c;
  c.handle = kHandleServiceZone;
  c.service_fraction = 0.5;        // 100 raw
  c.independent_fraction = 0.255;  // 51 raw (nearest 0.5 %)
  c.bail_off = true;
  c.counter = 9;
  CanFrame f;
  EncodeCommand(c, kDefaultCommandId, &f);
  EXPECT_EQ(f.id, 0x210u);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_FALSE(f.is_extended || f.is_remote || f.is_error);
  const std::uint8_t expect[7] = {2, 100, 51, 0x01, 0, 0, 9};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(f.data[i], expect[i]) << "byte " << i;
  EXPECT_EQ(f.data[7], Crc8J1850(expect, 7));
}

TEST(StandCommand, RoundTripEveryHandleAndPosition) {
  for (std::uint8_t h = 0; h <= kHandleMax; ++h) {
    for (int raw = 0; raw <= 200; raw += 7) {
      StandCommand c;
      c.handle = h;
      c.service_fraction = raw * 0.005;
      c.independent_fraction = (200 - raw) * 0.005;
      c.bail_off = (raw % 2) == 1;
      c.counter = static_cast<std::uint8_t>(raw % 16);
      CanFrame f;
      EncodeCommand(c, 0x123, &f);
      StandCommand d;
      ASSERT_EQ(DecodeCommand(f, 0x123, &d), RejectReason::kNone);
      EXPECT_EQ(d.handle, h);
      // Exact: both sides are raw * 0.005 computed the same way.
      EXPECT_EQ(d.service_fraction, raw * 0.005);
      EXPECT_EQ(d.independent_fraction, (200 - raw) * 0.005);
      EXPECT_EQ(d.bail_off, c.bail_off);
      EXPECT_EQ(d.counter, c.counter);
    }
  }
}

TEST(StandCommand, EncodeRoundsAndClampsFractions) {
  const struct {
    double in;
    int raw;
  } cases[] = {{0.0, 0},      {0.0024, 0}, {0.0026, 1}, {0.5, 100}, {0.9974, 199},
               {0.9976, 200}, {1.0, 200},  {1.7, 200},  {-0.3, 0},  {std::nan(""), 0}};
  for (const auto& c : cases) {
    StandCommand cmd;
    cmd.service_fraction = c.in;
    cmd.independent_fraction = c.in;
    CanFrame f;
    EncodeCommand(cmd, kDefaultCommandId, &f);
    EXPECT_EQ(f.data[1], c.raw) << c.in;
    EXPECT_EQ(f.data[2], c.raw) << c.in;
  }
  StandCommand cmd;
  cmd.counter = 0x1F;  // mod 16
  CanFrame f;
  EncodeCommand(cmd, kDefaultCommandId, &f);
  EXPECT_EQ(f.data[6], 0x0F);
}

// A valid command frame with byte `i` set to `v` and the CRC recomputed.
CanFrame CommandWith(int i, std::uint8_t v) {
  CanFrame f;
  EncodeCommand(StandCommand{}, kDefaultCommandId, &f);
  f.data[i] = v;
  f.data[7] = Crc8J1850(f.data, 7);
  return f;
}

TEST(StandCommand, RejectReasons) {
  StandCommand out;
  CanFrame good;
  EncodeCommand(StandCommand{}, kDefaultCommandId, &good);
  ASSERT_EQ(DecodeCommand(good, kDefaultCommandId, &out), RejectReason::kNone);

  CanFrame f = good;
  f.id = 0x211;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongId);
  f = good;
  f.is_extended = true;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongId);
  f = good;
  f.is_remote = true;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongId);
  f = good;
  f.is_error = true;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongId);
  for (int dlc : {0, 1, 7}) {
    f = good;
    f.dlc = static_cast<std::uint8_t>(dlc);
    EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongLength) << dlc;
  }
  f = good;
  f.data[7] ^= 0x01;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kBadCrc);
  f = good;
  f.data[0] = 3;  // valid value, stale CRC
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kBadCrc);

  // Ranges and reserved bits, each with a correct CRC.
  EXPECT_EQ(DecodeCommand(CommandWith(0, 7), kDefaultCommandId, &out), RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(0, 255), kDefaultCommandId, &out), RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(1, 201), kDefaultCommandId, &out), RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(2, 201), kDefaultCommandId, &out), RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(3, 0x02), kDefaultCommandId, &out),
            RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(4, 0x01), kDefaultCommandId, &out),
            RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(5, 0x80), kDefaultCommandId, &out),
            RejectReason::kOutOfRange);
  EXPECT_EQ(DecodeCommand(CommandWith(6, 0x10), kDefaultCommandId, &out),
            RejectReason::kOutOfRange);
  // The boundaries themselves are valid.
  EXPECT_EQ(DecodeCommand(CommandWith(0, 6), kDefaultCommandId, &out), RejectReason::kNone);
  EXPECT_EQ(DecodeCommand(CommandWith(1, 200), kDefaultCommandId, &out), RejectReason::kNone);
  EXPECT_EQ(DecodeCommand(CommandWith(2, 200), kDefaultCommandId, &out), RejectReason::kNone);
  EXPECT_EQ(DecodeCommand(CommandWith(3, 0x01), kDefaultCommandId, &out), RejectReason::kNone);
  EXPECT_EQ(DecodeCommand(CommandWith(6, 0x0F), kDefaultCommandId, &out), RejectReason::kNone);
}

TEST(StandCommand, CheckOrderIdLengthCrcRange) {
  // A frame wrong in every way reports the first check in the documented order.
  CanFrame f = CommandWith(0, 9);  // out of range
  f.data[7] ^= 0xFF;               // and bad CRC
  f.dlc = 5;                       // and short
  f.id = 0x555;                    // and another ID
  StandCommand out;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongId);
  f.id = kDefaultCommandId;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kWrongLength);
  f.dlc = 8;
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kBadCrc);
  f.data[7] = Crc8J1850(f.data, 7);
  EXPECT_EQ(DecodeCommand(f, kDefaultCommandId, &out), RejectReason::kOutOfRange);
}

TEST(StandCommand, RejectLeavesOutputUntouched) {
  StandCommand out;
  out.handle = kHandleEmergency;
  out.counter = 11;
  EXPECT_EQ(DecodeCommand(CommandWith(0, 9), kDefaultCommandId, &out), RejectReason::kOutOfRange);
  EXPECT_EQ(out.handle, kHandleEmergency);
  EXPECT_EQ(out.counter, 11);
}

TEST(RejectReasonName, EveryReasonHasADistinctName) {
  const RejectReason all[] = {RejectReason::kNone,          RejectReason::kWrongId,
                              RejectReason::kWrongLength,   RejectReason::kBadCrc,
                              RejectReason::kOutOfRange,    RejectReason::kRepeatedCounter,
                              RejectReason::kSkippedCounter};
  for (std::size_t i = 0; i < std::size(all); ++i) {
    for (std::size_t j = i + 1; j < std::size(all); ++j)
      EXPECT_STRNE(RejectReasonName(all[i]), RejectReasonName(all[j]));
  }
  EXPECT_STREQ(RejectReasonName(RejectReason::kBadCrc), "bad_crc");
}

// ------------------------------------------------------------------------------------------
// Alive counter.

TEST(AliveCounterCheck, FirstFrameOnlySetsTheReference) {
  AliveCounterCheck c;
  EXPECT_EQ(c.Check(5), RejectReason::kSkippedCounter);
  EXPECT_EQ(c.Check(6), RejectReason::kNone);
}

TEST(AliveCounterCheck, WrapsFrom15To0) {
  AliveCounterCheck c;
  c.Check(13);
  EXPECT_EQ(c.Check(14), RejectReason::kNone);
  EXPECT_EQ(c.Check(15), RejectReason::kNone);
  EXPECT_EQ(c.Check(0), RejectReason::kNone);
  EXPECT_EQ(c.Check(1), RejectReason::kNone);
  // A whole cycle of 16 consecutive counters is accepted.
  for (int i = 0; i < 32; ++i)
    EXPECT_EQ(c.Check(static_cast<std::uint8_t>((2 + i) % 16)), RejectReason::kNone) << i;
}

TEST(AliveCounterCheck, RepeatedAndSkipped) {
  AliveCounterCheck c;
  c.Check(3);
  EXPECT_EQ(c.Check(4), RejectReason::kNone);
  EXPECT_EQ(c.Check(4), RejectReason::kRepeatedCounter);
  EXPECT_EQ(c.Check(4), RejectReason::kRepeatedCounter);
  EXPECT_EQ(c.Check(5), RejectReason::kNone);            // the repeat did not move the reference
  EXPECT_EQ(c.Check(7), RejectReason::kSkippedCounter);  // 6 lost
  EXPECT_EQ(c.Check(8), RejectReason::kNone);            // resynchronised on 7
  EXPECT_EQ(c.Check(7), RejectReason::kSkippedCounter);  // backwards
  EXPECT_EQ(c.Check(8), RejectReason::kNone);
  EXPECT_EQ(c.Check(15), RejectReason::kSkippedCounter);
  EXPECT_EQ(c.Check(1), RejectReason::kSkippedCounter);  // 15 -> 1 skips 0
}

TEST(AliveCounterCheck, ResetForgetsTheReference) {
  AliveCounterCheck c;
  c.Check(3);
  c.Reset();
  EXPECT_EQ(c.Check(4), RejectReason::kSkippedCounter);  // unverifiable again
  EXPECT_EQ(c.Check(4), RejectReason::kRepeatedCounter);
  EXPECT_EQ(c.Check(5), RejectReason::kNone);
}

TEST(AliveCounterCheck, CounterAbove15IsOutOfRange) {
  AliveCounterCheck c;
  c.Check(3);
  EXPECT_EQ(c.Check(16), RejectReason::kOutOfRange);
  EXPECT_EQ(c.Check(4), RejectReason::kNone);  // reference unchanged
}

// ------------------------------------------------------------------------------------------
// EMULATOR_GAUGES and EMULATOR_STATUS.

TEST(Gauges, LayoutRoundingAndClamp) {
  Gauges g{90.0, 89.96, 140.04, -3.0};
  CanFrame f;
  EncodeGauges(g, kDefaultGaugesId, &f);
  EXPECT_EQ(f.id, 0x310u);
  EXPECT_EQ(f.dlc, 8);
  // 900 = 0x0384, 900 (89.96 rounds to 90.0), 1400 = 0x0578, 0 (negative clamps).
  const std::uint8_t expect[8] = {0x84, 0x03, 0x84, 0x03, 0x78, 0x05, 0x00, 0x00};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << "byte " << i;
  Gauges d;
  ASSERT_EQ(DecodeGauges(f, kDefaultGaugesId, &d), RejectReason::kNone);
  EXPECT_NEAR(d.er_psig, 90.0, 1e-12);
  EXPECT_NEAR(d.bp_psig, 90.0, 1e-12);
  EXPECT_NEAR(d.mr_psig, 140.0, 1e-12);
  EXPECT_EQ(d.loco_bc_psig, 0.0);

  EncodeGauges(Gauges{1e6, kGaugeMaxPsi, std::numeric_limits<double>::infinity(), std::nan("")},
               kDefaultGaugesId, &f);
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[1], 0xFF);
  EXPECT_EQ(f.data[2], 0xFF);
  EXPECT_EQ(f.data[3], 0xFF);
  EXPECT_EQ(f.data[4], 0xFF);
  EXPECT_EQ(f.data[5], 0xFF);
  EXPECT_EQ(f.data[6], 0x00);  // NaN -> 0
  EXPECT_EQ(f.data[7], 0x00);
}

TEST(Gauges, Rejects) {
  CanFrame f;
  EncodeGauges(Gauges{}, kDefaultGaugesId, &f);
  Gauges d;
  EXPECT_EQ(DecodeGauges(f, 0x311, &d), RejectReason::kWrongId);
  f.dlc = 6;
  EXPECT_EQ(DecodeGauges(f, kDefaultGaugesId, &d), RejectReason::kWrongLength);
}

TEST(Status, LayoutAndRoundTrip) {
  EmulatorStatus s;
  s.flow_cfm = 61.26;  // 613 raw = 0x0265
  s.penalty_active = true;
  s.emergency = true;
  s.counter = 12;
  CanFrame f;
  EncodeStatus(s, kDefaultStatusId, &f);
  EXPECT_EQ(f.id, 0x311u);
  const std::uint8_t expect[7] = {0x65, 0x02, 0x09, 0, 0, 0, 12};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(f.data[i], expect[i]) << "byte " << i;
  EXPECT_EQ(f.data[7], Crc8J1850(expect, 7));
  EmulatorStatus d;
  ASSERT_EQ(DecodeStatus(f, kDefaultStatusId, &d), RejectReason::kNone);
  EXPECT_NEAR(d.flow_cfm, 61.3, 1e-12);
  EXPECT_TRUE(d.penalty_active);
  EXPECT_FALSE(d.stand_timeout);
  EXPECT_FALSE(d.deadline_fault);
  EXPECT_TRUE(d.emergency);
  EXPECT_EQ(d.counter, 12);

  s = EmulatorStatus{};
  s.flow_cfm = -20.0;  // out of the pipe: the indicator reads 0
  s.stand_timeout = true;
  s.deadline_fault = true;
  EncodeStatus(s, kDefaultStatusId, &f);
  EXPECT_EQ(f.data[0], 0);
  EXPECT_EQ(f.data[1], 0);
  EXPECT_EQ(f.data[2], 0x06);
}

TEST(Status, Rejects) {
  CanFrame good;
  EncodeStatus(EmulatorStatus{}, kDefaultStatusId, &good);
  EmulatorStatus d;
  CanFrame f = good;
  f.id = 0x310;
  EXPECT_EQ(DecodeStatus(f, kDefaultStatusId, &d), RejectReason::kWrongId);
  f = good;
  f.dlc = 7;
  EXPECT_EQ(DecodeStatus(f, kDefaultStatusId, &d), RejectReason::kWrongLength);
  f = good;
  f.data[0] = 1;
  EXPECT_EQ(DecodeStatus(f, kDefaultStatusId, &d), RejectReason::kBadCrc);
  for (const auto& [byte, value] : {std::pair{2, 0x10}, {3, 1}, {4, 1}, {5, 1}, {6, 0x20}}) {
    f = good;
    f.data[byte] = static_cast<std::uint8_t>(value);
    f.data[7] = Crc8J1850(f.data, 7);
    EXPECT_EQ(DecodeStatus(f, kDefaultStatusId, &d), RejectReason::kOutOfRange) << byte;
  }
}

// ------------------------------------------------------------------------------------------
// Flow units and real-time safety.

TEST(KgPerSToScfm, StandardAirDefinition) {
  // 1 scfm of standard air (1.2041 kg/m3) is 1.2041 * 0.028316846592 / 60 kg/s.
  // = 0.0340963 kg per ft3 / 60 = 5.68272e-4 kg/s (to the 6 figures written here).
  EXPECT_NEAR(ScfmToKgPerS(1.0), 5.68272e-4, 5e-10);
  // 1 kg/s = 1 / 5.68272e-4 = 1759.72 scfm.
  EXPECT_NEAR(KgPerSToScfm(1.0), 1759.72, 0.005);
  EXPECT_NEAR(KgPerSToScfm(ScfmToKgPerS(123.4)), 123.4, 1e-12);
  // The density is standard air from the ideal gas law, p / (R T) at 101.325 kPa, 20 degC,
  // R = 287.05 J/(kg K), to the 5 figures given.
  EXPECT_NEAR(kStandardAirDensityKgPerM3, 101325.0 / (287.05 * 293.15), 5e-5);
}

TEST(Codec, NoAllocation) {
  CanFrame f;
  StandCommand c;
  Gauges g;
  EmulatorStatus s;
  AliveCounterCheck check;
  test::MallocCounter mc;
  EncodeCommand(StandCommand{}, kDefaultCommandId, &f);
  (void)DecodeCommand(f, kDefaultCommandId, &c);
  (void)check.Check(c.counter);
  EncodeGauges(Gauges{}, kDefaultGaugesId, &f);
  (void)DecodeGauges(f, kDefaultGaugesId, &g);
  EncodeStatus(EmulatorStatus{}, kDefaultStatusId, &f);
  (void)DecodeStatus(f, kDefaultStatusId, &s);
  EXPECT_EQ(mc.count(), 0);
}

}  // namespace
}  // namespace brake_hil::drivers::can
