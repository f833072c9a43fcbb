// aarvis-canmon: candump parsing (both formats), exact counting of injected
// losses / repeats / corruptions, named errors for malformed input, CLI modes.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "CppUTest/TestHarness.h"
#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/icd/e2e.hpp"
#include "aarvis/icd/messages.hpp"
#include "candump.hpp"
#include "monitor.hpp"

using aarvis::hal::CanFrame;
using namespace aarvis::canmon;
namespace icd = aarvis::icd;

namespace {

constexpr std::int64_t kPeriod = 16666667;
constexpr std::int64_t kT0 = 1700000000LL * 1000000000LL;

int run_canmon(const std::vector<std::string>& args, const std::string& input, std::string& out,
               std::string& err) {
  std::vector<const char*> argv{"aarvis-canmon"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::istringstream in(input);
  std::ostringstream o, e;
  const int rc = canmon_main(static_cast<int>(argv.size()), argv.data(), in, o, e);
  out = o.str();
  err = e.str();
  return rc;
}

bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

// One frame per line, candump -l format.
struct LogBuilder {
  std::string text;
  void add(const CanFrame& f) { text += format_log_line(f, "vcan0") + "\n"; }
};

CanFrame at(CanFrame f, std::int64_t t) {
  f.timestamp_ns = t;
  return f;
}

}  // namespace

TEST_GROUP(Candump){};

TEST(Candump, LogFormat) {
  CandumpLine l;
  std::string e;
  CHECK(parse_candump_line("(1700000000.123456) vcan0 301#0102030405060708", l, e) ==
        ParseResult::Frame);
  CHECK(l.has_time);
  CHECK(l.frame.timestamp_ns == 1700000000123456000LL);
  STRCMP_EQUAL("vcan0", l.iface.c_str());
  LONGS_EQUAL(0x301, l.frame.id);
  CHECK_FALSE(l.frame.extended);
  LONGS_EQUAL(8, l.frame.dlc);
  LONGS_EQUAL(0x08, l.frame.data[7]);
  CHECK(parse_candump_line("(1.5) can1 1ABCDEF0#", l, e) == ParseResult::Frame);
  CHECK(l.frame.extended);
  LONGS_EQUAL(0x1ABCDEF0, l.frame.id);
  LONGS_EQUAL(0, l.frame.dlc);
  CHECK(l.frame.timestamp_ns == 1500000000LL);
  CHECK(parse_candump_line("(2.000001) can0 123#R", l, e) == ParseResult::Frame);
  CHECK(l.remote);
  CHECK(parse_candump_line("   ", l, e) == ParseResult::Blank);
}

TEST(Candump, DefaultFormatWithAndWithoutTimestamp) {
  CandumpLine l;
  std::string e;
  CHECK(parse_candump_line("  vcan0  301   [8]  01 02 03 04 05 06 07 AB", l, e) ==
        ParseResult::Frame);
  CHECK_FALSE(l.has_time);
  LONGS_EQUAL(0x301, l.frame.id);
  LONGS_EQUAL(8, l.frame.dlc);
  LONGS_EQUAL(0xAB, l.frame.data[7]);
  CHECK(parse_candump_line(" (1700000001.000250)  vcan0  12345678   [2]  FF 00", l, e) ==
        ParseResult::Frame);
  CHECK(l.has_time);
  CHECK(l.frame.timestamp_ns == 1700000001000250000LL);
  CHECK(l.frame.extended);
  LONGS_EQUAL(2, l.frame.dlc);
  CHECK(parse_candump_line("  vcan0  301   [0]  remote request", l, e) == ParseResult::Frame);
  CHECK(l.remote);
}

TEST(Candump, MalformedLinesSayWhat) {
  CandumpLine l;
  std::string e;
  const char* bad[][2] = {
      {"(17x0.1) vcan0 301#00", "bad timestamp"},
      {"(1.0) vcan0 30#00", "bad CAN ID"},
      {"(1.0) vcan0 801#00", "above 7FF"},
      {"(1.0) vcan0 301#0G", "not hex"},
      {"(1.0) vcan0 301#012", "hex pairs"},
      {"(1.0) vcan0 301#000102030405060708", "0 to 8 bytes"},
      {"(1.0) vcan0 301##1", "CAN FD"},
      {"(1.0) vcan0 301#00 junk", "unexpected text"},
      {"(1.0) vcan0", "truncated"},
      {"  vcan0  301   [8]  01 02", "length [8] but 2 data bytes"},
      {"  vcan0  301   [9]  01", "bad length"},
      {"  vcan0  301   [1]  1", "bad data byte"},
  };
  for (const auto& b : bad) {
    e.clear();
    CHECK(parse_candump_line(b[0], l, e) == ParseResult::Error);
    CHECK_TEXT(contains(e, b[1]), (std::string(b[0]) + " -> " + e).c_str());
  }
}

TEST(Candump, FormatRoundTrip) {
  CanFrame f;
  icd::encode(icd::Command::Track, 3, icd::IdMap{}, f);
  f.timestamp_ns = 1700000000123456789LL;
  const std::string s = format_log_line(f, "vcan0");
  STRCMP_EQUAL("(1700000000.123456) vcan0 307#6003020000000000", s.c_str());
  CandumpLine l;
  std::string e;
  CHECK(parse_candump_line(s, l, e) == ParseResult::Frame);
  for (int i = 0; i < 8; ++i) LONGS_EQUAL(f.data[i], l.frame.data[i]);
}

TEST_GROUP(Monitor){};

// 10 s of traffic: the four 60 Hz frames every cycle, STATUS_A/B/C every 12th
// cycle (5 Hz), with injected faults; canmon must count exactly these.
TEST(Monitor, CountsExactlyTheInjectedFaults) {
  const icd::IdMap ids{};
  LogBuilder log;
  int status_cycle = 0;
  for (int k = 0; k < 600; ++k) {
    const std::int64_t t = kT0 + k * kPeriod;
    const auto c = static_cast<std::uint8_t>(k & 15);
    CanFrame f;
    icd::DroguePos p;
    p.x_m = 5.0 - k * 0.005;
    p.y_m = -0.1;
    p.state = icd::TrackState::Tracking;
    p.valid = true;
    icd::encode(p, c, ids, f);
    const CanFrame pos = f;
    // DROGUE_POS: a 20-frame burst (counter wraps) and one single loss: 21 lost
    if (!((k >= 100 && k < 120) || k == 300)) log.add(at(f, t));

    icd::DrogueQuality q;
    q.sigma_x_m = 0.05;
    icd::encode(q, c, ids, f);
    log.add(at(f, t));
    if (k == 50 || k == 51) log.add(at(f, t + 1000));   // 2 repeats (duplicated lines)
    if (k == 400) log.text.erase(log.text.rfind('('));  // 1 lost: remove the line just added

    icd::DrogueCriteria cr;
    cr.latency_ms = 20.0 + (k % 7);
    icd::encode(cr, c, ids, f);
    if (k == 200) f.data[3] ^= 0x04;  // bit error
    if (k == 201) f.data[0] ^= 0xFF;  // CRC byte hit
    log.add(at(f, t));                // 2 corrupt, no loss

    icd::DrogueRaw r;
    r.valid = true;
    r.source = icd::RawSource::Tracker;
    icd::encode(r, c, ids, f);
    if (k == 250) f.dlc = 7;  // wrong length
    if (k == 260) {           // a DROGUE_POS payload on the DROGUE_RAW ID: wrong data ID
      const std::uint32_t id = f.id;
      f = pos;
      f.id = id;
    }
    log.add(at(f, t));

    if (k % 12 == 0) {
      const auto sc = static_cast<std::uint8_t>(status_cycle & 15);
      ++status_cycle;
      icd::StatusA a;
      a.timing_slips = 2;
      a.tracking_enabled = true;
      icd::encode(a, sc, ids, f);
      if (k != 240) log.add(at(f, t + 2000));  // STATUS_A: 1 lost
      icd::StatusB b;
      icd::encode(b, sc, ids, f);
      log.add(at(f, t + 3000));
      icd::StatusC s;
      s.version_minor = 1;
      s.uptime_s = static_cast<std::uint32_t>(k / 60);
      icd::encode(s, sc, ids, f);
      log.add(at(f, t + 4000));
    }
    if (k == 10) {  // a foreign frame
      CanFrame other;
      other.id = 0x123;
      other.dlc = 2;
      log.add(at(other, t + 5000));
    }
    if (k == 20) {  // a valid command, then the same frame again
      icd::encode(icd::Command::Track, 0, ids, f);
      log.add(at(f, t + 6000));
      log.add(at(f, t + 7000));
    }
  }

  std::ofstream(std::string(AARVIS_TEST_TMP) + "/injected.log") << log.text;  // for inspection
  Monitor mon;
  std::istringstream in(log.text);
  std::string text;
  int lineno = 0;
  while (std::getline(in, text)) {
    ++lineno;
    CandumpLine l;
    std::string e;
    CHECK_TEXT(parse_candump_line(text, l, e) == ParseResult::Frame, e.c_str());
    mon.on_frame(l.frame, nullptr, nullptr);
  }
  using icd::MessageType;
  const icd::E2eCounters& pos = mon.e2e(MessageType::DroguePos);
  LONGS_EQUAL(21, pos.lost);
  LONGS_EQUAL(2, pos.loss_events);
  LONGS_EQUAL(0, pos.repeated + pos.corrupt + pos.wrong_length + pos.wrong_data_id);
  LONGS_EQUAL(579, pos.accepted);
  const icd::E2eCounters& qual = mon.e2e(MessageType::DrogueQuality);
  LONGS_EQUAL(2, qual.repeated);
  LONGS_EQUAL(1, qual.lost);
  LONGS_EQUAL(0, qual.corrupt + qual.wrong_length + qual.wrong_data_id);
  const icd::E2eCounters& crit = mon.e2e(MessageType::DrogueCriteria);
  LONGS_EQUAL(2, crit.corrupt);
  LONGS_EQUAL(0, crit.lost + crit.repeated + crit.wrong_length + crit.wrong_data_id);
  const icd::E2eCounters& raw = mon.e2e(MessageType::DrogueRaw);
  LONGS_EQUAL(1, raw.wrong_length);
  LONGS_EQUAL(1, raw.wrong_data_id);
  LONGS_EQUAL(0, raw.lost + raw.repeated + raw.corrupt);
  const icd::E2eCounters& sa = mon.e2e(MessageType::StatusA);
  LONGS_EQUAL(1, sa.lost);
  LONGS_EQUAL(0, sa.repeated + sa.corrupt);
  LONGS_EQUAL(0, mon.e2e(MessageType::StatusB).lost + mon.e2e(MessageType::StatusC).lost);
  const icd::E2eCounters& cmd = mon.e2e(MessageType::Command);
  LONGS_EQUAL(1, cmd.repeated);
  LONGS_EQUAL(1, mon.commands().accepted);
  LONGS_EQUAL(1, mon.commands().bad_counter);
  LONGS_EQUAL(1, mon.other_frames());
  LONGS_EQUAL(21 + 3 + 2 + 2 + 1 + 1, mon.e2e_errors());
  // The FC's receiver library on the same frames agrees on every class but
  // the long burst: 20 frames (333 ms) are beyond its 50 ms timeout, so it
  // restarts (INITIAL) rather than count them (docs/icd.md, "canmon's counts").
  const aarvis_rx_t& rx = mon.rx();
  const aarvis_rx_counts_t& rpos = rx.counts[AARVIS_RX_DROGUE_POS];
  LONGS_EQUAL(579, rpos.accepted);
  LONGS_EQUAL(2, rpos.initial);  // start, after the burst
  LONGS_EQUAL(1, rpos.lost);     // the single loss
  for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
    const icd::E2eCounters& e = mon.e2e(static_cast<MessageType>(m));
    const aarvis_rx_counts_t& n = rx.counts[m];
    LONGS_EQUAL(e.repeated, n.repeated);
    LONGS_EQUAL(e.corrupt, n.wrong_crc);
    LONGS_EQUAL(e.wrong_data_id, n.wrong_data_id);
    LONGS_EQUAL(e.wrong_length, n.wrong_length);
    LONGS_EQUAL(0, n.wrong_sequence + n.sync + n.bad_value);
    if (m != AARVIS_RX_DROGUE_POS) LONGS_EQUAL(e.lost, n.lost);
    if (m != AARVIS_RX_DROGUE_POS && m != AARVIS_RX_COMMAND) LONGS_EQUAL(e.accepted, n.accepted);
  }
  LONGS_EQUAL(1, rx.counts[AARVIS_RX_COMMAND].accepted);
  // rates: 60 Hz frames over 599 periods
  DOUBLES_EQUAL(60.0, mon.stats(MessageType::DrogueCriteria).rate_hz(), 1e-3);
  DOUBLES_EQUAL(0.0, mon.stats(MessageType::DrogueCriteria).jitter_s(), 1e-6);
  DOUBLES_EQUAL(5.0, mon.stats(MessageType::StatusB).rate_hz(), 1e-3);

  // The same log through the program: --fail-on-e2e gives exit 3, the summary
  // names the counts, and the CSV has one row per ICD frame.
  std::string out, err;
  const std::string csv_path = std::string(AARVIS_TEST_TMP) + "/canmon_test.csv";
  LONGS_EQUAL(3, run_canmon({"--fail-on-e2e", "--csv", csv_path, "-"}, log.text, out, err));
  CHECK_TEXT(contains(out, "e2e errors total: 30"), out.c_str());
  CHECK_TEXT(contains(out, "last position: x 2.005"), out.c_str());
  CHECK_TEXT(contains(out, "latency 24.00 ms"), out.c_str());  // k = 599: 20 + 599 % 7
  CHECK_TEXT(contains(out, "FC view at the last frame: valid 1, x 2005 y -100 z 0 mm"), out.c_str());
  std::ifstream csv(csv_path);
  std::string header;
  std::getline(csv, header);
  CHECK(contains(header, "time_s,can_id,message,counter,e2e,lost,decode,x_m"));
  int rows = 0;
  std::string row;
  while (std::getline(csv, row)) ++rows;
  LONGS_EQUAL(lineno - 1, rows);                          // every line but the foreign frame
  LONGS_EQUAL(0, run_canmon({"-"}, log.text, out, err));  // without --fail-on-e2e
}

TEST(Monitor, LinesModeAndDefaultFormatFromStdin) {
  CanFrame f;
  icd::DroguePos p;
  p.x_m = 1.234;
  p.y_m = -0.5;
  p.z_m = 0.25;
  p.state = icd::TrackState::Tracking;
  p.valid = true;
  icd::encode(p, 5, icd::IdMap{}, f);
  std::string line = "  vcan0  300   [8] ";
  char b[4];
  for (int i = 0; i < 8; ++i) {
    std::snprintf(b, sizeof b, " %02X", f.data[i]);
    line += b;
  }
  std::string out, err;
  LONGS_EQUAL(0, run_canmon({"--lines"}, line + "\n", out, err));
  CHECK_TEXT(contains(out,
                      "DROGUE_POS ctr=5 e2e=ok x_m=1.234 y_m=-0.500 z_m=0.250 "
                      "state=tracking valid=1"),
             out.c_str());
}

TEST_GROUP(CanmonCli){};

TEST(CanmonCli, MalformedFileNamesFileAndLine) {
  const std::string path = std::string(AARVIS_TEST_TMP) + "/bad.log";
  {
    std::ofstream f(path);
    f << "(1700000000.000000) vcan0 123#00\n\n(1700000000.016667) vcan0 3G1#00\n";
  }
  std::string out, err;
  LONGS_EQUAL(2, run_canmon({path}, "", out, err));
  CHECK_TEXT(contains(err, path + ":3: bad CAN ID '3G1'"), err.c_str());
  LONGS_EQUAL(2, run_canmon({"-"}, "  vcan0  301   [8]  01\n", out, err));
  CHECK_TEXT(contains(err, "<stdin>:1: length [8] but 1 data bytes"), err.c_str());
  LONGS_EQUAL(1, run_canmon({std::string(AARVIS_TEST_TMP) + "/missing.log"}, "", out, err));
  CHECK(contains(err, "cannot open"));
  LONGS_EQUAL(1, run_canmon({"--bogus"}, "", out, err));
  LONGS_EQUAL(1, run_canmon({"--base-id", "0x7FA"}, "", out, err));
}

TEST(CanmonCli, CommandLineForTheHostSimBoard) {
  std::string out, err;
  LONGS_EQUAL(0, run_canmon({"--command", "track", "--counter", "3"}, "", out, err));
  CHECK_TEXT(contains(out, " vcan0 307#6003020000000000"), out.c_str());
  LONGS_EQUAL(1, run_canmon({"--command", "fly"}, "", out, err));
  LONGS_EQUAL(1, run_canmon({"--command", "track", "--counter", "16"}, "", out, err));
  // what it writes, canmon reads back as an accepted command
  std::string log;
  run_canmon({"--command", "reset", "--counter", "0"}, "", log, err);
  LONGS_EQUAL(0, run_canmon({"--lines"}, log, out, err));
  CHECK_TEXT(contains(out, "COMMAND ctr=0 e2e=ok command=reset command_status=accepted"),
             out.c_str());
}

// The flight recorder's two codes (issue 20): written, and decoded back as
// accepted commands with their names; a code beyond them is a bad value.
TEST(CanmonCli, RecordStartAndStopCommandsAreWrittenAndDecoded) {
  std::string start, stop, out, err;
  LONGS_EQUAL(0, run_canmon({"--command", "record-start", "--counter", "1"}, "", start, err));
  CHECK_TEXT(contains(start, " vcan0 307#"), start.c_str());
  CHECK_TEXT(contains(start, "01040000000000"), start.c_str());  // counter 1, code 4
  LONGS_EQUAL(0, run_canmon({"--command", "record-stop", "--counter", "2"}, "", stop, err));
  CHECK_TEXT(contains(stop, "02050000000000"), stop.c_str());
  LONGS_EQUAL(0, run_canmon({"--lines"}, start + stop, out, err));
  CHECK_TEXT(contains(out, "command=record-start command_status=accepted"), out.c_str());
  CHECK_TEXT(contains(out, "command=record-stop command_status=accepted"), out.c_str());
  LONGS_EQUAL(1, run_canmon({"--command", "record"}, "", out, err));
  CHECK_TEXT(contains(err, "record-start|record-stop"), err.c_str());
  // code 6 with a good CRC: refused as a value, never a command
  namespace icd = aarvis::icd;
  CanFrame f;
  icd::encode(icd::Command::RecordStop, 3, icd::IdMap{}, f);
  f.data[2] = 6;
  icd::e2e_protect(f, icd::data_id(icd::MessageType::Command), 3);
  char line[96];
  CHECK(aarvis::hal::sim::format_candump_line(f, 1'000'000'000, "vcan0", line, sizeof line) > 0);
  LONGS_EQUAL(0, run_canmon({"--lines"}, line, out, err));
  CHECK_TEXT(contains(out, "command_status=bad-value"), out.c_str());
}

TEST(CanmonCli, LiveOnAMissingInterfaceFailsClearly) {
  std::string out, err;
  LONGS_EQUAL(1, run_canmon({"--live", "nosuchcan0"}, "", out, err));
  CHECK_TEXT(contains(err, "nosuchcan0"), err.c_str());
}

// ---- issue 19: octal base IDs, time going back, comments, a BOM, --command LOG ----

namespace {
// n DROGUE_POS frames with counters 0.., at the given times (in periods from kT0).
std::string pos_log(const std::vector<int>& periods) {
  LogBuilder log;
  std::uint8_t c = 0;
  for (int p : periods) {
    CanFrame f;
    icd::DroguePos m;
    m.valid = true;
    icd::encode(m, c++, icd::IdMap{}, f);
    log.add(at(f, kT0 + p * kPeriod));
  }
  return log.text;
}
}  // namespace

TEST(CanmonCli, BaseIdIsDecimalOrHexNeverOctal) {
  std::string out, err;
  // 0600 was octal (0x180): every frame "not ICD", exit 0 even with --fail-on-e2e.
  LONGS_EQUAL(1, run_canmon({"--base-id", "0600"}, "", out, err));
  CHECK_TEXT(contains(err, "--base-id '0600': a leading 0 is ambiguous (octal?): write it in "
                           "decimal (600) or hex (0x600)"),
             err.c_str());
  LONGS_EQUAL(1, run_canmon({"--base-id", "0x"}, "", out, err));
  LONGS_EQUAL(1, run_canmon({"--base-id", "3OO"}, "", out, err));
  const std::string log = pos_log({0, 1, 2});
  LONGS_EQUAL(0, run_canmon({"--base-id", "768", "-"}, log, out, err));  // 768 = 0x300
  CHECK_TEXT(contains(out, "3 frames (0 not ICD), base ID 0x300"), out.c_str());
  LONGS_EQUAL(0, run_canmon({"--base-id", "0x300", "-"}, log, out, err));
  CHECK_TEXT(contains(out, "3 frames (0 not ICD), base ID 0x300"), out.c_str());
  LONGS_EQUAL(0, run_canmon({"--base-id", "0", "-"}, "", out, err));
}

TEST(CanmonCli, TimeGoingBackwardsIsFlagged) {
  // Frame 3 is stamped before frame 2: min_ms used to come out negative and
  // nothing was said.
  const std::string log = pos_log({0, 2, 1, 3});
  std::string out, err;
  LONGS_EQUAL(0, run_canmon({"-"}, log, out, err));
  CHECK_TEXT(contains(err, "<stdin>:3: warning: time goes backwards"), err.c_str());
  CHECK_TEXT(contains(out, "time went backwards: 1 frames"), out.c_str());
  CHECK_FALSE_TEXT(contains(out, " -"), out.c_str());  // no negative interval anywhere
  LONGS_EQUAL(3, run_canmon({"--fail-on-e2e", "-"}, log, out, err));
  // In time order the same frames pass --fail-on-e2e.
  LONGS_EQUAL(0, run_canmon({"--fail-on-e2e", "-"}, pos_log({0, 1, 2, 3}), out, err));
}

TEST(Candump, CommentsAndAByteOrderMarkAreNotFrames) {
  CandumpLine l;
  std::string e;
  CHECK(parse_candump_line("# recorded on the tanker", l, e) == ParseResult::Blank);
  CHECK(parse_candump_line("   #indented", l, e) == ParseResult::Blank);
  bool bom = false;
  STRCMP_EQUAL("(1.0) vcan0 301#00",
               strip_utf8_bom("\xEF\xBB\xBF(1.0) vcan0 301#00", bom).c_str());
  CHECK_TRUE(bom);
  // Both in a file: what --can-in accepts, canmon reads (it used to say
  // "bad CAN ID 'vcan0'" for the BOM and refuse the comment).
  std::string out, err;
  const std::string log = "\xEF\xBB\xBF# commands\n" + pos_log({0, 1});
  LONGS_EQUAL(0, run_canmon({"-"}, log, out, err));
  CHECK_TEXT(contains(out, "2 frames (0 not ICD)"), (out + err).c_str());
  const std::string log2 = "\xEF\xBB\xBF" + pos_log({0, 1});
  LONGS_EQUAL(0, run_canmon({"-"}, log2, out, err));
  CHECK_TEXT(contains(out, "2 frames (0 not ICD)"), (out + err).c_str());
}

TEST(CanmonCli, CommandWithALogIsRefused) {
  std::string out, err;
  LONGS_EQUAL(1, run_canmon({"--command", "track", "run.log"}, "", out, err));
  CHECK_TEXT(contains(err, "--command writes a COMMAND frame and reads no log: drop 'run.log'"),
             err.c_str());
  CHECK_TRUE(out.empty());
}

// The monitor's parser and the host-sim board's --can-in parser
// (hal::sim::parse_candump_line) agree on log-format lines with a full
// timestamp: what one skips the other skips, what one refuses the other
// refuses. (canmon reads more on purpose: candump's default format, lines
// without a timestamp, timed on arrival, and other fraction widths; the
// board delivers by time, so it needs candump -l's "(s.uuuuuu)".)
TEST(Candump, TheMonitorAndTheBoardAgreeOnLogLines) {
  enum Kind { Skip, Frame, Error };
  const char* lines[] = {"",
                         "   ",
                         "\t",
                         "# comment",
                         "  # indented comment",
                         "\t#tab",
                         "(1.000000) vcan0 301#00",
                         "(1.000000) vcan0 301#0011223344556677",
                         "(12.345678) can1 12345678#AB",
                         "(1.000000) vcan0 301#00\r",
                         "(1.000000) vcan0 301#00 junk",
                         "(1.000000) vcan0 3G1#00",
                         "(1.000000) vcan0 801#00",
                         "(1.000000) vcan0 301#0",
                         "(1.000000) vcan0 301##00",
                         "(1.000000)",
                         "x # not a comment"};
  for (const char* text : lines) {
    CandumpLine l;
    std::string e;
    const ParseResult r = parse_candump_line(text, l, e);
    const Kind mon = r == ParseResult::Blank ? Skip : r == ParseResult::Frame ? Frame : Error;
    CanFrame f;
    const Kind board = aarvis::hal::sim::candump_line_is_blank_or_comment(text) ? Skip
                       : aarvis::hal::sim::parse_candump_line(text, f)      ? Frame
                                                                             : Error;
    LONGS_EQUAL_TEXT(board, mon, text);
  }
}

// DROGUE_INTEGRITY in the CSV: the protection levels and the reason names
// have their own columns (they were only in --lines).
TEST(Monitor, TheCsvCarriesTheProtectionLevelsAndReasons) {
  icd::DrogueIntegrity m;
  m.pl_x_m = 0.31;
  m.pl_y_m = 0.04;
  m.pl_z_m = 0.05;
  m.reasons = 1U << 5;  // protection
  CanFrame f;
  icd::encode(m, 1, icd::IdMap{}, f);
  LogBuilder log;
  log.add(at(f, kT0));
  std::string out, err;
  const std::string csv_path = std::string(AARVIS_TEST_TMP) + "/canmon_integrity.csv";
  LONGS_EQUAL(0, run_canmon({"--csv", csv_path, "-"}, log.text, out, err));
  std::ifstream csv(csv_path);
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  CHECK_TEXT(contains(header, ",pl_x_m,pl_y_m,pl_z_m,reasons"), header.c_str());
  CHECK_TEXT(contains(row, ",0.31,0.04,0.05,protection"), row.c_str());
}
