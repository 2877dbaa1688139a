// candecode: decodes candump output through a DBC file.
//
//   candump -L vcan0 | candecode                      # config/can/brake-stand.dbc
//   candecode --dbc my.dbc capture.log
//
// Reads `candump -L` / `candump -l` log lines ("(1436509052.249713) vcan0 310#84F3...") or the
// default screen format ("  vcan0  310   [8]  84 F3 ..."), one frame per line, and prints
//
//   1436509052.249713 310 EMULATOR_GAUGES ER=90.0 psi BP=89.5 psi MR=140.0 psi LocoBC=0.0 psi
//     Speed=25.50 mph
//
// i.e. time (s, "-" without a timestamp), identifier (hex), message name, then every signal
// as name=value [unit]; value-table names in parentheses. A message with a signal named CRC8
// in byte 7 gets its CRC-8 SAE J1850 over bytes 0..6 checked ("crc=ok" or "crc=BAD(...)").
// Unknown identifiers print as "unknown" with their bytes; error frames as "error_frame".
//
// Exit status: 0 every line decoded and every CRC matched; 1 a line did not parse (reported
// on stderr with its line number and skipped), a CRC failed or a frame's length differs from
// the DBC's; 2 bad command line or DBC file.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "config/loader/config_dir.h"
#include "config/loader/dbc.h"
#include "drivers/can/brake_stand_codec.h"
#include "drivers/can/replay_source.h"

namespace {

using brake_hil::config::DbcDatabase;
using brake_hil::config::DbcMessage;
using brake_hil::config::DbcSignal;
using brake_hil::drivers::can::CanFrame;

constexpr int kExitOk = 0;
constexpr int kExitBadFrames = 1;
constexpr int kExitBadInput = 2;

std::string DefaultDbc() { return brake_hil::config::DefaultConfigPath("can/brake-stand.dbc"); }

// Fewest decimals (0..9) that show x exactly, e.g. 0.1 -> 1, 0.5 -> 1, 2 -> 0.
int Decimals(double x) {
  for (int d = 0; d < 9; ++d) {
    const double scaled = x * std::pow(10.0, d);
    if (std::fabs(scaled - std::round(scaled)) <= 1e-9 * std::fmax(1.0, std::fabs(scaled)))
      return d;
  }
  return 9;
}

std::string FormatValue(const DbcSignal& s, const std::uint8_t data[8]) {
  const double v = brake_hil::config::DecodeSignal(s, data);
  const int d = std::max(Decimals(s.factor), Decimals(s.offset));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", d, v == 0.0 ? 0.0 : v);  // no "-0"
  std::string out = s.name + "=" + buf;
  const std::int64_t raw =
      brake_hil::config::RawToInteger(s, brake_hil::config::ExtractRaw(s, data));
  if (const std::string* name = s.ValueName(raw)) out += "(" + *name + ")";
  if (!s.unit.empty()) out += " " + s.unit;
  return out;
}

std::string Bytes(const CanFrame& f) {
  std::string out;
  char buf[4];
  for (int i = 0; i < f.dlc; ++i) {
    std::snprintf(buf, sizeof buf, "%s%02X", i == 0 ? "" : " ", f.data[i]);
    out += buf;
  }
  return out;
}

std::string ErrorClasses(std::uint32_t c) {
  // linux/can/error.h error classes.
  static const struct {
    std::uint32_t bit;
    const char* name;
  } kClasses[] = {{0x001, "tx-timeout"},   {0x002, "lost-arbitration"}, {0x004, "controller"},
                  {0x008, "protocol"},     {0x010, "transceiver"},      {0x020, "no-ack"},
                  {0x040, "bus-off"},      {0x080, "bus-error"},        {0x100, "restarted"},
                  {0x200, "error-counter"}};
  std::string out;
  for (const auto& k : kClasses) {
    if ((c & k.bit) == 0) continue;
    if (!out.empty()) out += ",";
    out += k.name;
  }
  return out.empty() ? "none" : out;
}

// The CRC8 signal this tool knows how to check: 8 bits, Intel, in byte 7.
const DbcSignal* CrcSignal(const DbcMessage& m) {
  const DbcSignal* s = m.FindSignal("CRC8");
  if (s == nullptr || s->length != 8 || !s->little_endian || s->start_bit != 56) return nullptr;
  return s;
}

// Decodes one frame into a line; returns false if it is bad (CRC, length).
bool DecodeLine(const DbcDatabase& db, const CanFrame& f, std::string* line) {
  char head[64];
  const long long sec = f.rx_time_ns / 1'000'000'000;
  const long long usec = (f.rx_time_ns % 1'000'000'000) / 1000;
  if (f.rx_time_ns != 0) {
    std::snprintf(head, sizeof head, "%lld.%06lld ", sec, usec);
  } else {
    std::snprintf(head, sizeof head, "- ");
  }
  *line = head;
  char id[16];
  std::snprintf(id, sizeof id, (f.is_extended || f.is_error) ? "%08" PRIX32 : "%03" PRIX32, f.id);
  *line += id;
  if (f.is_error) {
    *line += " error_frame class=" + ErrorClasses(f.id) + " " + Bytes(f);
    return true;
  }
  const DbcMessage* m = db.FindMessage(f.id, f.is_extended);
  if (m == nullptr) {
    *line += " unknown [" + std::to_string(f.dlc) + "]";
    if (f.is_remote) {
      *line += " remote_request";
    } else if (f.dlc > 0) {
      *line += " " + Bytes(f);
    }
    return true;
  }
  *line += " " + m->name;
  if (f.is_remote) {
    *line += " remote_request";
    return true;
  }
  if (f.dlc != m->dlc) {
    *line += " bad_length=" + std::to_string(f.dlc) + " (DBC: " + std::to_string(m->dlc) + ") " +
             Bytes(f);
    return false;
  }
  for (const DbcSignal& s : m->signals) *line += " " + FormatValue(s, f.data);
  if (CrcSignal(*m) != nullptr) {
    const std::uint8_t want = brake_hil::drivers::can::Crc8J1850(f.data, 7);
    if (want == f.data[7]) {
      *line += " crc=ok";
    } else {
      char buf[48];
      std::snprintf(buf, sizeof buf, " crc=BAD(byte7=0x%02X, expected 0x%02X)", f.data[7], want);
      *line += buf;
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Decodes candump output (-L log or screen format) through a DBC file."};
  std::string dbc_path = DefaultDbc();
  std::string input = "-";
  app.add_option("--dbc", dbc_path, "DBC file")->capture_default_str();
  app.add_option("input", input, "candump output to read; - for stdin")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return e.get_exit_code() == 0 ? rc : kExitBadInput;
  }

  DbcDatabase db;
  try {
    db = brake_hil::config::LoadDbc(dbc_path);
  } catch (const brake_hil::config::ConfigError& e) {
    std::fprintf(stderr, "candecode: %s\n", e.what());
    return kExitBadInput;
  }

  std::ifstream file;
  std::istream* in = &std::cin;
  if (input != "-") {
    file.open(input);
    if (!file) {
      std::fprintf(stderr, "candecode: %s: cannot read file\n", input.c_str());
      return kExitBadInput;
    }
    in = &file;
  }
  const std::string where = input == "-" ? "stdin" : input;

  int rc = kExitOk;
  std::string text;
  std::string out;
  long long number = 0;
  while (std::getline(*in, text)) {
    ++number;
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    CanFrame f;
    std::string why;
    if (!brake_hil::drivers::can::ParseCandumpLine(text, &f, &why)) {
      std::fprintf(stderr, "candecode: %s: line %lld: %s\n", where.c_str(), number, why.c_str());
      rc = kExitBadFrames;
      continue;
    }
    if (!DecodeLine(db, f, &out)) rc = kExitBadFrames;
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);  // live use behind candump: one line per frame as it comes
  }
  return rc;
}
