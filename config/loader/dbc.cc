#include "config/loader/dbc.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "config/loader/quantity.h"

namespace brake_hil::config {
namespace {

// ------------------------------------------------------------------------------------------
// Tokens.

enum class Tok { kIdent, kNumber, kString, kPunct, kEnd };

struct Token {
  Tok kind{Tok::kEnd};
  std::string text;  // identifier, number text, string contents, or the punctuation character
  int line{0};
};

bool IsIdentStart(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool IsIdentChar(char c) { return IsIdentStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<Token> Run() {
    std::vector<Token> out;
    while (true) {
      SkipSpaceAndComments();
      if (pos_ >= text_.size()) break;
      const char c = text_[pos_];
      Token t;
      t.line = line_;
      if (c == '"') {
        t.kind = Tok::kString;
        t.text = ReadString();
      } else if (IsIdentStart(c)) {
        t.kind = Tok::kIdent;
        const std::size_t b = pos_;
        while (pos_ < text_.size() && IsIdentChar(text_[pos_])) ++pos_;
        t.text = std::string(text_.substr(b, pos_ - b));
      } else if (IsDigit(c) || ((c == '-' || c == '+' || c == '.') && pos_ + 1 < text_.size() &&
                                (IsDigit(text_[pos_ + 1]) || text_[pos_ + 1] == '.'))) {
        t.kind = Tok::kNumber;
        t.text = ReadNumber();
      } else if (std::strchr(":|@()[],;+-", c) != nullptr) {
        t.kind = Tok::kPunct;
        t.text = std::string(1, c);
        ++pos_;
      } else {
        throw ConfigError(file_, "line " + std::to_string(line_),
                          std::string("unexpected character '") + c + "'");
      }
      out.push_back(std::move(t));
    }
    Token end;
    end.line = line_;
    out.push_back(end);
    return out;
  }

 private:
  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;  // "//" line comment
      } else {
        break;
      }
    }
  }

  std::string ReadString() {
    const int start_line = line_;
    ++pos_;  // opening quote
    std::string s;
    while (true) {
      if (pos_ >= text_.size())
        throw ConfigError(file_, "line " + std::to_string(start_line),
                          "unterminated string (no closing '\"')");
      const char c = text_[pos_++];
      if (c == '"') break;
      if (c == '\\' && pos_ < text_.size() && (text_[pos_] == '"' || text_[pos_] == '\\')) {
        s.push_back(text_[pos_++]);
        continue;
      }
      if (c == '\n') ++line_;
      s.push_back(c);
    }
    return s;
  }

  std::string ReadNumber() {
    const std::size_t b = pos_;
    if (text_[pos_] == '-' || text_[pos_] == '+') ++pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (IsDigit(c) || c == '.' || c == 'x' || c == 'X' || (c >= 'a' && c <= 'f') ||
          (c >= 'A' && c <= 'F')) {
        ++pos_;
      } else if ((c == '-' || c == '+') && (text_[pos_ - 1] == 'e' || text_[pos_ - 1] == 'E')) {
        ++pos_;
      } else {
        break;
      }
    }
    return std::string(text_.substr(b, pos_ - b));
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_{0};
  int line_{1};
};

// Top-level keywords of the DBC format (Vector "DBC File Format Documentation" 1.0.5).
const std::set<std::string>& Keywords() {
  static const std::set<std::string> k = {"VERSION",
                                          "NS_",
                                          "BS_",
                                          "BU_",
                                          "BO_",
                                          "SG_",
                                          "CM_",
                                          "BA_DEF_",
                                          "BA_DEF_DEF_",
                                          "BA_",
                                          "VAL_",
                                          "VAL_TABLE_",
                                          "SIG_VALTYPE_",
                                          "SIG_GROUP_",
                                          "BO_TX_BU_",
                                          "EV_",
                                          "ENVVAR_DATA_",
                                          "SGTYPE_",
                                          "SGTYPE_VAL_",
                                          "BA_DEF_SGTYPE_",
                                          "BA_SGTYPE_",
                                          "SIG_TYPE_REF_",
                                          "SIGTYPE_VALTYPE_",
                                          "BA_DEF_REL_",
                                          "BA_REL_",
                                          "BA_DEF_DEF_REL_",
                                          "BU_SG_REL_",
                                          "BU_EV_REL_",
                                          "BU_BO_REL_",
                                          "SG_MUL_VAL_",
                                          "CAT_DEF_",
                                          "CAT_",
                                          "FILTER",
                                          "EV_DATA_",
                                          "NS_DESC_"};
  return k;
}

// Statements that are skipped whole (up to their ';').
const std::set<std::string>& Skipped() {
  static const std::set<std::string> k = {"BA_DEF_",          "BA_DEF_DEF_", "VAL_TABLE_",
                                          "SIG_GROUP_",       "BO_TX_BU_",   "EV_",
                                          "ENVVAR_DATA_",     "SGTYPE_",     "SGTYPE_VAL_",
                                          "BA_DEF_SGTYPE_",   "BA_SGTYPE_",  "SIG_TYPE_REF_",
                                          "SIGTYPE_VALTYPE_", "BA_DEF_REL_", "BA_REL_",
                                          "BA_DEF_DEF_REL_",  "BU_SG_REL_",  "BU_EV_REL_",
                                          "BU_BO_REL_",       "CAT_DEF_",    "CAT_",
                                          "FILTER",           "EV_DATA_"};
  return k;
}

constexpr std::uint32_t kExtendedFlag = 0x80000000u;
constexpr std::uint32_t kSffMask = 0x7FFu;
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;

// ------------------------------------------------------------------------------------------
// Parser.

class Parser {
 public:
  Parser(std::vector<Token> tokens, const std::string& file)
      : toks_(std::move(tokens)), file_(file) {}

  DbcDatabase Run() {
    DbcDatabase db;
    db.file = file_;
    DbcMessage* current = nullptr;  // the last BO_, which SG_ lines belong to
    while (Peek().kind != Tok::kEnd) {
      const Token& t = Next();
      if (t.kind != Tok::kIdent)
        Fail(t.line, "expected a keyword (BO_, SG_, CM_, ...), got " + Describe(t));
      const std::string& kw = t.text;
      if (kw != "SG_") current = nullptr;
      if (kw == "VERSION") {
        db.version = Expect(Tok::kString, "the version string").text;
      } else if (kw == "NS_") {
        ExpectPunct(":");
        // New-symbol list: names up to the next "NAME :" (BS_:), as cantools reads it.
        while (Peek().kind == Tok::kIdent &&
               !(PeekAt(1).kind == Tok::kPunct && PeekAt(1).text == ":"))
          Next();
      } else if (kw == "BS_") {
        ExpectPunct(":");
        // Optional baud rate "BS_: 500000 : 1,2": skip the rest of the line.
        while (Peek().kind != Tok::kEnd && Peek().line == t.line && Peek().kind != Tok::kIdent)
          Next();
      } else if (kw == "BU_") {
        ExpectPunct(":");
        // Node names, on the BU_ line.
        while (Peek().kind == Tok::kIdent && Peek().line == t.line &&
               Keywords().count(Peek().text) == 0)
          db.nodes.push_back(Next().text);
      } else if (kw == "BO_") {
        db.messages.push_back(ParseMessage(t.line));
        current = &db.messages.back();
      } else if (kw == "SG_") {
        if (current == nullptr) Fail(t.line, "SG_ outside a message (no BO_ before it)");
        current->signals.push_back(ParseSignal(t.line, *current));
      } else if (kw == "CM_") {
        ParseComment(t.line, &db);
      } else if (kw == "BA_") {
        ParseAttribute(t.line, &db);
      } else if (kw == "VAL_") {
        ParseValues(t.line, &db);
      } else if (kw == "SIG_VALTYPE_") {
        ParseSigValType(t.line);
      } else if (kw == "SG_MUL_VAL_") {
        Fail(t.line, "extended multiplexing (SG_MUL_VAL_) is not supported");
      } else if (Skipped().count(kw) != 0) {
        SkipStatement(t.line, kw);
      } else {
        Fail(t.line, "unknown keyword '" + kw + "'");
      }
    }
    return db;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& why) const {
    throw ConfigError(file_, "line " + std::to_string(line), why);
  }

  static std::string Describe(const Token& t) {
    switch (t.kind) {
      case Tok::kIdent:
        return "'" + t.text + "'";
      case Tok::kNumber:
        return "number " + t.text;
      case Tok::kString:
        return "a string";
      case Tok::kPunct:
        return "'" + t.text + "'";
      case Tok::kEnd:
        return "end of file";
    }
    return "?";
  }

  const Token& Peek() const { return toks_[pos_]; }
  const Token& PeekAt(std::size_t k) const {
    return toks_[pos_ + k < toks_.size() ? pos_ + k : toks_.size() - 1];
  }
  const Token& Next() {
    const Token& t = toks_[pos_];
    if (t.kind != Tok::kEnd) ++pos_;
    return t;
  }
  const Token& Expect(Tok kind, const std::string& what) {
    const Token& t = Next();
    if (t.kind != kind) Fail(t.line, "expected " + what + ", got " + Describe(t));
    return t;
  }
  void ExpectPunct(const char* p) {
    const Token& t = Next();
    if (t.kind != Tok::kPunct || t.text != p)
      Fail(t.line, std::string("expected '") + p + "', got " + Describe(t));
  }
  bool AcceptPunct(const char* p) {
    if (Peek().kind == Tok::kPunct && Peek().text == p) {
      Next();
      return true;
    }
    return false;
  }

  double Number(const std::string& what) {
    const Token& t = Expect(Tok::kNumber, what);
    std::string_view s = t.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
      Fail(t.line, "'" + t.text + "' is not a number (" + what + ")");
    return v;
  }

  // A non-negative integer (decimal; "0x" hex is accepted too, some tools write it).
  std::uint64_t Unsigned(const std::string& what) {
    const Token& t = Expect(Tok::kNumber, what);
    std::string_view s = t.text;
    int base = 10;
    if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
      s.remove_prefix(2);
      base = 16;
    }
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size())
      Fail(t.line, "'" + t.text + "' is not a non-negative integer (" + what + ")");
    return v;
  }

  std::int64_t Signed(const std::string& what) {
    const Token& t = Expect(Tok::kNumber, what);
    std::string_view s = t.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size())
      Fail(t.line, "'" + t.text + "' is not an integer (" + what + ")");
    return v;
  }

  void SkipStatement(int line, const std::string& kw) {
    while (true) {
      const Token& t = Next();
      if (t.kind == Tok::kEnd) Fail(line, kw + " statement has no closing ';'");
      if (t.kind == Tok::kPunct && t.text == ";") return;
    }
  }

  void ExpectSemicolon(int line, const std::string& kw) {
    const Token& t = Next();
    if (t.kind != Tok::kPunct || t.text != ";")
      Fail(t.kind == Tok::kEnd ? line : t.line,
           "expected ';' to end the " + kw + " statement, got " + Describe(t));
  }

  // The message a CM_/BA_/VAL_ names by its file identifier (with the extended bit).
  DbcMessage* MessageByFileId(DbcDatabase* db, std::uint64_t file_id, int line,
                              const std::string& kw) {
    for (auto& m : db->messages) {
      const std::uint64_t fid = m.is_extended ? (m.id | kExtendedFlag) : m.id;
      if (fid == file_id) return &m;
    }
    Fail(line, kw + " names message " + std::to_string(file_id) + ", which no BO_ defines");
  }

  DbcSignal* SignalOf(DbcMessage* m, const std::string& name, int line, const std::string& kw) {
    for (auto& s : m->signals)
      if (s.name == name) return &s;
    Fail(line, kw + " names signal '" + name + "', which message " + m->name + " does not have");
  }

  DbcMessage ParseMessage(int line) {
    DbcMessage m;
    m.line = line;
    const std::uint64_t file_id = Unsigned("the message identifier");
    if (file_id > 0xFFFFFFFFu)
      Fail(line, "message identifier " + std::to_string(file_id) + " is too large");
    const auto fid = static_cast<std::uint32_t>(file_id);
    m.is_extended = (fid & kExtendedFlag) != 0;
    m.id = fid & ~kExtendedFlag;
    if (!m.is_extended && m.id > kSffMask)
      Fail(line, "message identifier " + std::to_string(fid) +
                     " is above 2047 (0x7FF) without the extended flag (bit 31, +2147483648)");
    if (m.is_extended && m.id > kEffMask)
      Fail(line, "extended identifier " + std::to_string(m.id) + " is above 0x1FFFFFFF");
    m.name = Expect(Tok::kIdent, "the message name").text;
    ExpectPunct(":");
    const std::uint64_t dlc = Unsigned("the message length");
    if (dlc > 8)
      Fail(line, "message " + m.name + " has length " + std::to_string(dlc) +
                     " (only classic CAN, 0..8 bytes, is supported)");
    m.dlc = static_cast<int>(dlc);
    m.transmitter = Expect(Tok::kIdent, "the transmitting node").text;
    if (db_ids_.count({m.id, m.is_extended}) != 0)
      Fail(line, "message identifier " + std::to_string(m.id) + " is defined twice");
    db_ids_.insert({m.id, m.is_extended});
    if (!db_names_.insert(m.name).second)
      Fail(line, "message name " + m.name + " is defined twice");
    return m;
  }

  DbcSignal ParseSignal(int line, const DbcMessage& m) {
    DbcSignal s;
    s.line = line;
    s.name = Expect(Tok::kIdent, "the signal name").text;
    if (Peek().kind == Tok::kIdent) {
      Fail(line, "signal " + s.name + " is multiplexed ('" + Peek().text +
                     "'); multiplexed signals are not supported");
    }
    ExpectPunct(":");
    const std::uint64_t start = Unsigned("the start bit");
    ExpectPunct("|");
    const std::uint64_t length = Unsigned("the signal length");
    ExpectPunct("@");
    // "1+" lexes as the number 1 and '+'; "0-" as 0 and '-'.
    const std::uint64_t order = Unsigned("the byte order (0 = Motorola, 1 = Intel)");
    if (order > 1)
      Fail(line, "byte order must be 0 (Motorola) or 1 (Intel), got " + std::to_string(order));
    s.little_endian = order == 1;
    if (AcceptPunct("+")) {
      s.is_signed = false;
    } else if (AcceptPunct("-")) {
      s.is_signed = true;
    } else {
      Fail(Peek().line,
           "expected '+' (unsigned) or '-' (signed) after the byte order, got " + Describe(Peek()));
    }
    ExpectPunct("(");
    s.factor = Number("the factor");
    ExpectPunct(",");
    s.offset = Number("the offset");
    ExpectPunct(")");
    ExpectPunct("[");
    s.minimum = Number("the minimum");
    ExpectPunct("|");
    s.maximum = Number("the maximum");
    ExpectPunct("]");
    const Token& unit = Expect(Tok::kString, "the unit string");
    s.unit = unit.text;
    // Receivers: names separated by ',' (or spaces) on the unit's line.
    while (Peek().kind == Tok::kIdent && Peek().line == unit.line &&
           Keywords().count(Peek().text) == 0) {
      s.receivers.push_back(Next().text);
      if (!(Peek().kind == Tok::kPunct && Peek().text == "," && Peek().line == unit.line)) continue;
      Next();
    }

    if (length < 1 || length > 64)
      Fail(line,
           "signal " + s.name + " has length " + std::to_string(length) + " (must be 1..64 bits)");
    if (start > 63)
      Fail(line,
           "signal " + s.name + " has start bit " + std::to_string(start) + " (must be 0..63)");
    s.start_bit = static_cast<int>(start);
    s.length = static_cast<int>(length);
    if (s.factor == 0.0) Fail(line, "signal " + s.name + " has factor 0");
    // Fits in the message: Intel grows from the LSB upwards in the little-endian bit numbering;
    // Motorola grows from the MSB towards later bytes.
    const int frame_bits = m.dlc * 8;
    int last = 0;
    if (s.little_endian) {
      last = s.start_bit + s.length - 1;
    } else {
      const int msb_pos = (s.start_bit / 8) * 8 + 7 - s.start_bit % 8;
      last = msb_pos + s.length - 1;
    }
    if (last >= frame_bits)
      Fail(line, "signal " + s.name + " (start bit " + std::to_string(s.start_bit) + ", length " +
                     std::to_string(s.length) + ", " + (s.little_endian ? "Intel" : "Motorola") +
                     ") does not fit in the " + std::to_string(m.dlc) + "-byte message " + m.name);
    const std::uint64_t mask = SignalBitMask(s);
    for (const auto& other : m.signals) {
      if (other.name == s.name)
        Fail(line, "signal " + s.name + " is defined twice in message " + m.name);
      if ((SignalBitMask(other) & mask) != 0)
        Fail(line, "signal " + s.name + " overlaps signal " + other.name + " in message " + m.name);
    }
    return s;
  }

  void ParseComment(int line, DbcDatabase* db) {
    if (Peek().kind == Tok::kString) {
      db->comment = Next().text;
    } else {
      const Token& what = Expect(Tok::kIdent, "BU_, BO_, SG_, EV_ or a string");
      if (what.text == "BU_" || what.text == "EV_") {
        Expect(Tok::kIdent, "the node or variable name");
        Expect(Tok::kString, "the comment string");
      } else if (what.text == "BO_") {
        DbcMessage* m = MessageByFileId(db, Unsigned("the message identifier"), line, "CM_");
        m->comment = Expect(Tok::kString, "the comment string").text;
      } else if (what.text == "SG_") {
        DbcMessage* m = MessageByFileId(db, Unsigned("the message identifier"), line, "CM_");
        const std::string name = Expect(Tok::kIdent, "the signal name").text;
        DbcSignal* s = SignalOf(m, name, line, "CM_");
        s->comment = Expect(Tok::kString, "the comment string").text;
      } else {
        Fail(what.line, "CM_ of unknown object type '" + what.text + "'");
      }
    }
    ExpectSemicolon(line, "CM_");
  }

  void ParseAttribute(int line, DbcDatabase* db) {
    const std::string name = Expect(Tok::kString, "the attribute name").text;
    DbcMessage* msg = nullptr;
    if (Peek().kind == Tok::kIdent) {
      const std::string what = Next().text;
      if (what == "BO_") {
        msg = MessageByFileId(db, Unsigned("the message identifier"), line, "BA_");
      } else if (what == "SG_") {
        DbcMessage* m = MessageByFileId(db, Unsigned("the message identifier"), line, "BA_");
        SignalOf(m, Expect(Tok::kIdent, "the signal name").text, line, "BA_");
      } else if (what == "BU_" || what == "EV_") {
        Expect(Tok::kIdent, "the node or variable name");
      } else {
        Fail(line, "BA_ of unknown object type '" + what + "'");
      }
    }
    if (name == "GenMsgCycleTime" && msg != nullptr) {
      const std::int64_t v = Signed("the cycle time in ms");
      if (v < 0 || v > 0x7FFFFFFF)
        Fail(line,
             "GenMsgCycleTime of " + msg->name + " must be >= 0 ms, got " + std::to_string(v));
      msg->cycle_time_ms = static_cast<int>(v);
    } else {
      const Token& v = Next();
      if (v.kind != Tok::kNumber && v.kind != Tok::kString)
        Fail(v.line, "expected the attribute value, got " + Describe(v));
    }
    ExpectSemicolon(line, "BA_");
  }

  void ParseValues(int line, DbcDatabase* db) {
    if (Peek().kind == Tok::kIdent) {  // VAL_ of an environment variable: skipped
      SkipStatement(line, "VAL_");
      return;
    }
    DbcMessage* m = MessageByFileId(db, Unsigned("the message identifier"), line, "VAL_");
    DbcSignal* s = SignalOf(m, Expect(Tok::kIdent, "the signal name").text, line, "VAL_");
    s->value_names.clear();
    while (Peek().kind == Tok::kNumber) {
      const std::int64_t raw = Signed("the raw value");
      s->value_names.emplace_back(raw, Expect(Tok::kString, "the value description").text);
    }
    ExpectSemicolon(line, "VAL_");
  }

  void ParseSigValType(int line) {
    const std::uint64_t id = Unsigned("the message identifier");
    const std::string name = Expect(Tok::kIdent, "the signal name").text;
    AcceptPunct(":");
    const std::uint64_t type = Unsigned("the value type");
    if (type != 0)
      Fail(line, "signal " + name + " of message " + std::to_string(id) +
                     " is a float (SIG_VALTYPE_ " + std::to_string(type) +
                     "); float signals are not supported");
    ExpectSemicolon(line, "SIG_VALTYPE_");
  }

  std::vector<Token> toks_;
  std::size_t pos_{0};
  const std::string& file_;
  std::set<std::pair<std::uint32_t, bool>> db_ids_;
  std::set<std::string> db_names_;
};

std::uint64_t LowMask(int length) {
  return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1;
}

// Motorola: linear position of the MSB when bits are numbered from byte 0's bit 7 (= 0).
int MotorolaMsbPosition(int start_bit) { return (start_bit / 8) * 8 + 7 - start_bit % 8; }

}  // namespace

const std::string* DbcSignal::ValueName(std::int64_t raw) const {
  for (const auto& [v, n] : value_names)
    if (v == raw) return &n;
  return nullptr;
}

const DbcSignal* DbcMessage::FindSignal(std::string_view signal_name) const {
  for (const auto& s : signals)
    if (s.name == signal_name) return &s;
  return nullptr;
}

const DbcMessage* DbcDatabase::FindMessage(std::uint32_t id, bool is_extended) const {
  for (const auto& m : messages)
    if (m.id == id && m.is_extended == is_extended) return &m;
  return nullptr;
}

const DbcMessage* DbcDatabase::FindMessageByName(std::string_view message_name) const {
  for (const auto& m : messages)
    if (m.name == message_name) return &m;
  return nullptr;
}

DbcDatabase ParseDbc(std::string_view text, const std::string& file) {
  Parser parser(Lexer(text, file).Run(), file);
  return parser.Run();
}

DbcDatabase LoadDbc(const std::string& path) { return ParseDbc(ReadConfigFile(path), path); }

std::uint64_t SignalBitMask(const DbcSignal& signal) noexcept {
  if (signal.little_endian) return LowMask(signal.length) << signal.start_bit;
  std::uint64_t mask = 0;
  const int msb = MotorolaMsbPosition(signal.start_bit);
  for (int p = msb; p < msb + signal.length && p < 64; ++p)
    mask |= std::uint64_t{1} << ((p / 8) * 8 + 7 - p % 8);
  return mask;
}

std::uint64_t ExtractRaw(const DbcSignal& signal, const std::uint8_t data[8]) noexcept {
  std::uint64_t v = 0;
  if (signal.little_endian) {
    for (int i = 7; i >= 0; --i) v = (v << 8) | data[i];
    return (v >> signal.start_bit) & LowMask(signal.length);
  }
  for (int i = 0; i < 8; ++i) v = (v << 8) | data[i];
  const int shift = 64 - MotorolaMsbPosition(signal.start_bit) - signal.length;
  return (v >> shift) & LowMask(signal.length);
}

std::int64_t RawToInteger(const DbcSignal& signal, std::uint64_t raw) noexcept {
  raw &= LowMask(signal.length);
  if (signal.is_signed && signal.length < 64 && (raw >> (signal.length - 1)) != 0)
    raw |= ~LowMask(signal.length);  // sign-extend
  return static_cast<std::int64_t>(raw);
}

double DecodeSignal(const DbcSignal& signal, const std::uint8_t data[8]) noexcept {
  const std::uint64_t raw = ExtractRaw(signal, data);
  const double r =
      signal.is_signed ? static_cast<double>(RawToInteger(signal, raw)) : static_cast<double>(raw);
  return r * signal.factor + signal.offset;
}

std::uint64_t PhysicalToRaw(const DbcSignal& signal, double physical) noexcept {
  const double r = std::round((physical - signal.offset) / signal.factor);  // half away from 0
  if (std::isnan(r)) return 0;
  const int n = signal.length;
  if (signal.is_signed) {
    const double lo = -std::ldexp(1.0, n - 1);
    const double hi = std::ldexp(1.0, n - 1) - 1.0;
    std::int64_t v = 0;
    if (r <= lo) {
      v = n >= 64 ? INT64_MIN : -(std::int64_t{1} << (n - 1));
    } else if (r >= hi) {
      v = n >= 64 ? INT64_MAX : (std::int64_t{1} << (n - 1)) - 1;
    } else {
      v = static_cast<std::int64_t>(r);
    }
    return static_cast<std::uint64_t>(v) & LowMask(n);
  }
  if (r <= 0.0) return 0;
  if (r >= std::ldexp(1.0, n)) return LowMask(n);
  return static_cast<std::uint64_t>(r) & LowMask(n);
}

void InsertRaw(const DbcSignal& signal, std::uint64_t raw, std::uint8_t data[8]) noexcept {
  raw &= LowMask(signal.length);
  std::uint64_t v = 0;
  if (signal.little_endian) {
    for (int i = 7; i >= 0; --i) v = (v << 8) | data[i];
    const std::uint64_t m = LowMask(signal.length) << signal.start_bit;
    v = (v & ~m) | (raw << signal.start_bit);
    for (int i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(v >> (8 * i));
    return;
  }
  for (int i = 0; i < 8; ++i) v = (v << 8) | data[i];
  const int shift = 64 - MotorolaMsbPosition(signal.start_bit) - signal.length;
  const std::uint64_t m = LowMask(signal.length) << shift;
  v = (v & ~m) | (raw << shift);
  for (int i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(v >> (8 * (7 - i)));
}

void EncodeSignal(const DbcSignal& signal, double physical, std::uint8_t data[8]) noexcept {
  InsertRaw(signal, PhysicalToRaw(signal, physical), data);
}

}  // namespace brake_hil::config
