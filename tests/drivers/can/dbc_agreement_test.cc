// The codec (drivers/can/brake_stand_codec.cc) and the DBC (config/can/brake-stand.dbc, the
// source of truth) agree: every field the codec writes decodes through the DBC's signal to the
// same value within half an LSB, every signal written through the DBC decodes through the
// codec, the bits the DBC leaves uncovered are exactly the ones the codec keeps at 0 and
// rejects when set, and identifiers, lengths and cycle times match the codec's defaults.

#include <gtest/gtest.h>

#include <cctype>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "config/loader/dbc.h"
#include "config/loader/scenario.h"
#include "drivers/can/brake_stand_codec.h"
#include "tests/test_utilities/fixtures.h"

namespace brake_hil::drivers::can {
namespace {

using config::DbcDatabase;
using config::DbcMessage;
using config::DbcSignal;

const DbcDatabase& Dbc() {
  static const DbcDatabase db = config::LoadDbc(test::SourceDir() + "/config/can/brake-stand.dbc");
  return db;
}

const DbcMessage& Message(const char* name) {
  const DbcMessage* m = Dbc().FindMessageByName(name);
  if (m == nullptr) {
    ADD_FAILURE() << "no message " << name << " in the DBC";
    static const DbcMessage empty;
    return empty;
  }
  return *m;
}

const DbcSignal& Signal(const DbcMessage& m, const char* name) {
  const DbcSignal* s = m.FindSignal(name);
  if (s == nullptr) {
    ADD_FAILURE() << "no signal " << name << " in " << m.name;
    static const DbcSignal empty = [] {
      DbcSignal e;
      e.length = 1;
      return e;
    }();
    return empty;
  }
  return *s;
}

double Decode(const DbcMessage& m, const char* name, const CanFrame& f) {
  return config::DecodeSignal(Signal(m, name), f.data);
}

// Half an LSB of a signal, plus rounding noise of the double arithmetic.
double HalfLsb(const DbcMessage& m, const char* name) {
  return 0.5 * Signal(m, name).factor * (1.0 + 1e-9);
}

// Bits of the frame that no DBC signal covers (little-endian uint64 numbering).
std::uint64_t UncoveredBits(const DbcMessage& m) {
  std::uint64_t covered = 0;
  for (const auto& s : m.signals) covered |= config::SignalBitMask(s);
  return ~covered;
}

void SetBit(CanFrame* f, int bit) {
  f->data[bit / 8] |= static_cast<std::uint8_t>(1u << (bit % 8));
}
bool GetBit(const CanFrame& f, int bit) { return ((f.data[bit / 8] >> (bit % 8)) & 1u) != 0; }

// "FullService" -> "full_service".
std::string SnakeCase(const std::string& camel) {
  std::string out;
  for (char c : camel) {
    if (std::isupper(static_cast<unsigned char>(c)) && !out.empty()) out.push_back('_');
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Message table.

TEST(DbcAgreement, IdsLengthsAndCycleTimes) {
  ASSERT_EQ(Dbc().messages.size(), 3u);
  const struct {
    const char* name;
    std::uint32_t id;
    int period_ms;
    const char* transmitter;
  } expect[] = {{"STAND_COMMAND", kDefaultCommandId, kDefaultCommandPeriodMs, "STAND"},
                {"EMULATOR_GAUGES", kDefaultGaugesId, kDefaultGaugesPeriodMs, "EMULATOR"},
                {"EMULATOR_STATUS", kDefaultStatusId, kDefaultStatusPeriodMs, "EMULATOR"}};
  for (const auto& e : expect) {
    const DbcMessage& m = Message(e.name);
    EXPECT_EQ(m.id, e.id) << e.name;
    EXPECT_FALSE(m.is_extended) << e.name;
    EXPECT_EQ(m.dlc, kFrameDlc) << e.name;
    EXPECT_EQ(m.cycle_time_ms, e.period_ms) << e.name;
    EXPECT_EQ(m.transmitter, e.transmitter) << e.name;
    for (const auto& s : m.signals) {
      EXPECT_TRUE(s.little_endian) << e.name << "." << s.name;  // Intel byte order throughout
      EXPECT_FALSE(s.is_signed) << e.name << "." << s.name;
    }
  }
  EXPECT_EQ(Dbc().nodes, (std::vector<std::string>{"STAND", "EMULATOR"}));
}

TEST(DbcAgreement, ScalingsAndRanges) {
  const DbcMessage& cmd = Message("STAND_COMMAND");
  EXPECT_EQ(Signal(cmd, "AutoHandle").maximum, kHandleMax);
  // Positions are percent in the DBC, fractions in the codec.
  EXPECT_DOUBLE_EQ(Signal(cmd, "ServiceZonePosition").factor, 100.0 * kFractionPerBit);
  EXPECT_DOUBLE_EQ(Signal(cmd, "ServiceZonePosition").maximum,
                   100.0 * kFractionPerBit * kFractionRawMax);
  EXPECT_DOUBLE_EQ(Signal(cmd, "IndependentBrake").factor, 100.0 * kFractionPerBit);
  EXPECT_DOUBLE_EQ(Signal(cmd, "IndependentBrake").maximum,
                   100.0 * kFractionPerBit * kFractionRawMax);
  const DbcMessage& g = Message("EMULATOR_GAUGES");
  for (const char* n : {"ER", "BP", "MR", "LocoBC"}) {
    EXPECT_DOUBLE_EQ(Signal(g, n).factor, kPsiPerBit) << n;
    EXPECT_DOUBLE_EQ(Signal(g, n).maximum, kGaugeMaxPsi) << n;
    EXPECT_EQ(Signal(g, n).unit, "psi") << n;
  }
  const DbcMessage& st = Message("EMULATOR_STATUS");
  EXPECT_DOUBLE_EQ(Signal(st, "FlowIndicator").factor, kCfmPerBit);
  EXPECT_DOUBLE_EQ(Signal(st, "FlowIndicator").maximum, kFlowMaxCfm);
}

TEST(DbcAgreement, HandleValueTableNamesTheModelPositions) {
  // VAL_ AutoHandle names every wire value 0..kHandleMax, and each is the models' handle
  // position of that value (config::HandleName is the canonical name list).
  const DbcSignal& h = Signal(Message("STAND_COMMAND"), "AutoHandle");
  ASSERT_EQ(h.value_names.size(), static_cast<std::size_t>(kHandleMax) + 1);
  for (int v = 0; v <= kHandleMax; ++v) {
    const std::string* name = h.ValueName(v);
    ASSERT_NE(name, nullptr) << v;
    EXPECT_EQ(SnakeCase(*name), config::HandleName(static_cast<models::HandlePosition>(v))) << v;
  }
  EXPECT_EQ(*h.ValueName(kHandleFullService), "FullService");
  EXPECT_EQ(*h.ValueName(kHandleEmergency), "Emergency");
}

// ------------------------------------------------------------------------------------------
// STAND_COMMAND.

std::vector<StandCommand> CommandCases() {
  std::vector<StandCommand> v;
  // Edges: every handle, fractions at 0, 1 and either side of a half-LSB boundary (exact ties
  // are left out: there the two encoders may round apart, both within half an LSB), counter 0
  // and 15.
  for (std::uint8_t h = 0; h <= kHandleMax; ++h) {
    for (double frac : {0.0, 0.0024, 0.0026, 0.5, 0.9974, 0.9976, 1.0}) {
      for (std::uint8_t counter : {std::uint8_t{0}, std::uint8_t{15}}) {
        v.push_back({h, frac, 1.0 - frac, counter == 15, counter});
      }
    }
  }
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> handle(0, kHandleMax);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  std::uniform_int_distribution<int> counter(0, 15);
  for (int i = 0; i < 2000; ++i) {
    v.push_back({static_cast<std::uint8_t>(handle(rng)), frac(rng), frac(rng),
                 counter(rng) % 2 == 1, static_cast<std::uint8_t>(counter(rng))});
  }
  return v;
}

TEST(DbcAgreement, CommandCodecToDbc) {
  const DbcMessage& m = Message("STAND_COMMAND");
  const std::uint64_t reserved = UncoveredBits(m);
  for (const StandCommand& c : CommandCases()) {
    CanFrame f;
    EncodeCommand(c, m.id, &f);
    EXPECT_EQ(Decode(m, "AutoHandle", f), c.handle);
    EXPECT_NEAR(Decode(m, "ServiceZonePosition", f), 100.0 * c.service_fraction,
                HalfLsb(m, "ServiceZonePosition"));
    EXPECT_NEAR(Decode(m, "IndependentBrake", f), 100.0 * c.independent_fraction,
                HalfLsb(m, "IndependentBrake"));
    EXPECT_EQ(Decode(m, "BailOff", f), c.bail_off ? 1.0 : 0.0);
    EXPECT_EQ(Decode(m, "AliveCounter", f), c.counter);
    EXPECT_EQ(Decode(m, "CRC8", f), Crc8J1850(f.data, 7));
    for (int bit = 0; bit < 64; ++bit) {
      if ((reserved >> bit) & 1u) {
        EXPECT_FALSE(GetBit(f, bit)) << "reserved bit " << bit;
      }
    }
  }
}

TEST(DbcAgreement, CommandDbcToCodec) {
  const DbcMessage& m = Message("STAND_COMMAND");
  for (const StandCommand& c : CommandCases()) {
    CanFrame f;
    f.id = m.id;
    f.dlc = static_cast<std::uint8_t>(m.dlc);
    config::EncodeSignal(Signal(m, "AutoHandle"), c.handle, f.data);
    config::EncodeSignal(Signal(m, "ServiceZonePosition"), 100.0 * c.service_fraction, f.data);
    config::EncodeSignal(Signal(m, "IndependentBrake"), 100.0 * c.independent_fraction, f.data);
    config::EncodeSignal(Signal(m, "BailOff"), c.bail_off ? 1.0 : 0.0, f.data);
    config::EncodeSignal(Signal(m, "AliveCounter"), c.counter, f.data);
    config::InsertRaw(Signal(m, "CRC8"), Crc8J1850(f.data, 7), f.data);
    StandCommand d;
    ASSERT_EQ(DecodeCommand(f, m.id, &d), RejectReason::kNone);
    EXPECT_EQ(d.handle, c.handle);
    EXPECT_NEAR(d.service_fraction, c.service_fraction, 0.5 * kFractionPerBit * (1 + 1e-9));
    EXPECT_NEAR(d.independent_fraction, c.independent_fraction, 0.5 * kFractionPerBit * (1 + 1e-9));
    EXPECT_EQ(d.bail_off, c.bail_off);
    EXPECT_EQ(d.counter, c.counter);
    // And the two encoders make the same bytes.
    CanFrame e;
    EncodeCommand(c, m.id, &e);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(e.data[i], f.data[i]) << "byte " << i;
  }
}

TEST(DbcAgreement, CommandReservedBitsAreRejected) {
  // Every bit the DBC does not describe is reserved: the codec rejects a frame with it set
  // (CRC correct). A bit the DBC does describe, set alone, gives its signal the raw value 2^k:
  // the codec accepts it exactly when that is within the DBC's [min|max] (AutoHandle bits 3..7
  // make 8..128 > 6 and are rejected; every single position bit is <= 200 and accepted).
  const DbcMessage& m = Message("STAND_COMMAND");
  const std::uint64_t reserved = UncoveredBits(m);
  int reserved_count = 0;
  for (int bit = 0; bit < 56; ++bit) {
    CanFrame f;
    EncodeCommand(StandCommand{}, m.id, &f);
    SetBit(&f, bit);
    f.data[7] = Crc8J1850(f.data, 7);
    StandCommand d;
    const RejectReason r = DecodeCommand(f, m.id, &d);
    if ((reserved >> bit) & 1u) {
      ++reserved_count;
      EXPECT_EQ(r, RejectReason::kOutOfRange) << "reserved bit " << bit;
    } else {
      // A single covered bit: raw value 2^k of its signal; out of range only if above the
      // DBC's maximum.
      const DbcSignal* owner = nullptr;
      for (const auto& s : m.signals)
        if ((config::SignalBitMask(s) >> bit) & 1u) owner = &s;
      ASSERT_NE(owner, nullptr);
      const double value = config::DecodeSignal(*owner, f.data);
      EXPECT_EQ(r, value <= owner->maximum ? RejectReason::kNone : RejectReason::kOutOfRange)
          << owner->name << " bit " << bit;
    }
  }
  // byte 3 bits 1..7, bytes 4-5, byte 6 bits 4..7.
  EXPECT_EQ(reserved_count, 7 + 16 + 4);
}

// ------------------------------------------------------------------------------------------
// EMULATOR_GAUGES.

std::vector<Gauges> GaugeCases() {
  std::vector<Gauges> v = {{0.0, 0.0, 0.0, 0.0},
                           {kGaugeMaxPsi, kGaugeMaxPsi, kGaugeMaxPsi, kGaugeMaxPsi},
                           {90.0, 89.96, 140.0, 64.04},
                           {0.06, 0.0499, 6553.46, 6553.44}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> psi(0.0, kGaugeMaxPsi);
  std::uniform_real_distribution<double> working(0.0, 160.0);  // the pressures a rig shows
  for (int i = 0; i < 1000; ++i) v.push_back({psi(rng), psi(rng), psi(rng), psi(rng)});
  for (int i = 0; i < 1000; ++i)
    v.push_back({working(rng), working(rng), working(rng), working(rng)});
  return v;
}

TEST(DbcAgreement, GaugesBothWays) {
  const DbcMessage& m = Message("EMULATOR_GAUGES");
  const char* names[4] = {"ER", "BP", "MR", "LocoBC"};
  for (const Gauges& g : GaugeCases()) {
    const double in[4] = {g.er_psig, g.bp_psig, g.mr_psig, g.loco_bc_psig};
    CanFrame f;
    EncodeGauges(g, m.id, &f);
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(Decode(m, names[i], f), in[i], HalfLsb(m, names[i])) << names[i];

    CanFrame r;
    r.id = m.id;
    r.dlc = static_cast<std::uint8_t>(m.dlc);
    for (int i = 0; i < 4; ++i) config::EncodeSignal(Signal(m, names[i]), in[i], r.data);
    Gauges d;
    ASSERT_EQ(DecodeGauges(r, m.id, &d), RejectReason::kNone);
    const double out[4] = {d.er_psig, d.bp_psig, d.mr_psig, d.loco_bc_psig};
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(out[i], in[i], 0.5 * kPsiPerBit * (1 + 1e-9)) << names[i];
    for (int i = 0; i < 8; ++i) EXPECT_EQ(r.data[i], f.data[i]) << "byte " << i;
  }
  EXPECT_EQ(UncoveredBits(m), 0u);  // all 64 bits are gauges
}

// ------------------------------------------------------------------------------------------
// EMULATOR_STATUS.

std::vector<EmulatorStatus> StatusCases() {
  std::vector<EmulatorStatus> v;
  for (int flags = 0; flags < 16; ++flags) {
    for (double flow : {0.0, 0.04, 0.06, 61.26, kFlowMaxCfm}) {
      for (std::uint8_t counter : {std::uint8_t{0}, std::uint8_t{15}}) {
        v.push_back({flow, (flags & 1) != 0, (flags & 2) != 0, (flags & 4) != 0, (flags & 8) != 0,
                     counter});
      }
    }
  }
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> flow(0.0, kFlowMaxCfm);
  std::uniform_int_distribution<int> bits(0, 15);
  for (int i = 0; i < 2000; ++i) {
    const int b = bits(rng);
    v.push_back({flow(rng), (b & 1) != 0, (b & 2) != 0, (b & 4) != 0, (b & 8) != 0,
                 static_cast<std::uint8_t>(bits(rng))});
  }
  return v;
}

TEST(DbcAgreement, StatusBothWays) {
  const DbcMessage& m = Message("EMULATOR_STATUS");
  const std::uint64_t reserved = UncoveredBits(m);
  for (const EmulatorStatus& s : StatusCases()) {
    CanFrame f;
    EncodeStatus(s, m.id, &f);
    EXPECT_NEAR(Decode(m, "FlowIndicator", f), s.flow_cfm, HalfLsb(m, "FlowIndicator"));
    EXPECT_EQ(Decode(m, "PenaltyActive", f), s.penalty_active ? 1.0 : 0.0);
    EXPECT_EQ(Decode(m, "StandTimeout", f), s.stand_timeout ? 1.0 : 0.0);
    EXPECT_EQ(Decode(m, "DeadlineFault", f), s.deadline_fault ? 1.0 : 0.0);
    EXPECT_EQ(Decode(m, "Emergency", f), s.emergency ? 1.0 : 0.0);
    EXPECT_EQ(Decode(m, "AliveCounter", f), s.counter);
    EXPECT_EQ(Decode(m, "CRC8", f), Crc8J1850(f.data, 7));
    for (int bit = 0; bit < 64; ++bit) {
      if ((reserved >> bit) & 1u) {
        EXPECT_FALSE(GetBit(f, bit)) << "reserved bit " << bit;
      }
    }

    CanFrame r;
    r.id = m.id;
    r.dlc = static_cast<std::uint8_t>(m.dlc);
    config::EncodeSignal(Signal(m, "FlowIndicator"), s.flow_cfm, r.data);
    config::EncodeSignal(Signal(m, "PenaltyActive"), s.penalty_active, r.data);
    config::EncodeSignal(Signal(m, "StandTimeout"), s.stand_timeout, r.data);
    config::EncodeSignal(Signal(m, "DeadlineFault"), s.deadline_fault, r.data);
    config::EncodeSignal(Signal(m, "Emergency"), s.emergency, r.data);
    config::EncodeSignal(Signal(m, "AliveCounter"), s.counter, r.data);
    config::InsertRaw(Signal(m, "CRC8"), Crc8J1850(r.data, 7), r.data);
    EmulatorStatus d;
    ASSERT_EQ(DecodeStatus(r, m.id, &d), RejectReason::kNone);
    EXPECT_NEAR(d.flow_cfm, s.flow_cfm, 0.5 * kCfmPerBit * (1 + 1e-9));
    EXPECT_EQ(d.penalty_active, s.penalty_active);
    EXPECT_EQ(d.stand_timeout, s.stand_timeout);
    EXPECT_EQ(d.deadline_fault, s.deadline_fault);
    EXPECT_EQ(d.emergency, s.emergency);
    EXPECT_EQ(d.counter, s.counter);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(r.data[i], f.data[i]) << "byte " << i;
  }
}

TEST(DbcAgreement, StatusReservedBitsAreRejected) {
  const DbcMessage& m = Message("EMULATOR_STATUS");
  const std::uint64_t reserved = UncoveredBits(m);
  int reserved_count = 0;
  for (int bit = 0; bit < 56; ++bit) {
    CanFrame f;
    EncodeStatus(EmulatorStatus{}, m.id, &f);
    SetBit(&f, bit);
    f.data[7] = Crc8J1850(f.data, 7);
    EmulatorStatus d;
    const bool is_reserved = ((reserved >> bit) & 1u) != 0;
    reserved_count += is_reserved ? 1 : 0;
    EXPECT_EQ(DecodeStatus(f, m.id, &d),
              is_reserved ? RejectReason::kOutOfRange : RejectReason::kNone)
        << "bit " << bit;
  }
  EXPECT_EQ(reserved_count, 4 + 24 + 4);  // byte 2 bits 4..7, bytes 3-5, byte 6 bits 4..7
}

}  // namespace
}  // namespace brake_hil::drivers::can
