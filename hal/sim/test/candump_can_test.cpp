#include "aarvis/hal/sim/candump_can.hpp"

#include <CppUTest/TestHarness.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "aarvis/hal/sim/lockstep_clock.hpp"
#include "alloc_guard.hpp"

using namespace aarvis;

TEST_GROUP(Candump){};

TEST(Candump, FormatsTheCandumpLogLine) {
  hal::CanFrame f;
  f.id = 0x190;
  f.dlc = 4;
  f.data[0] = 0x01;
  f.data[1] = 0x02;
  f.data[2] = 0xA0;
  f.data[3] = 0xFF;
  char line[64];
  const int n = hal::sim::format_candump_line(f, 1'500'000'999LL, "vcan0", line, sizeof line);
  STRCMP_EQUAL("(1.500000) vcan0 190#0102A0FF\n", line);
  LONGS_EQUAL(30, n);
  f.id = 0x5;
  f.dlc = 0;
  (void)hal::sim::format_candump_line(f, 0, "can1", line, sizeof line);
  STRCMP_EQUAL("(0.000000) can1 005#\n", line);
  f.extended = true;
  f.id = 0x18DAF110;
  f.dlc = 1;
  f.data[0] = 0x7;
  (void)hal::sim::format_candump_line(f, 12'000'001'000LL, "vcan0", line, sizeof line);
  STRCMP_EQUAL("(12.000001) vcan0 18DAF110#07\n", line);
}

TEST(Candump, ParsesWhatItFormats) {
  hal::CanFrame in;
  in.id = 0x7FF;
  in.dlc = 8;
  for (int i = 0; i < 8; ++i) in.data[i] = static_cast<std::uint8_t>(0x11 * i);
  char line[64];
  (void)hal::sim::format_candump_line(in, 3'141'592'000LL, "vcan0", line, sizeof line);
  hal::CanFrame out;
  char iface[16];
  CHECK_TRUE(hal::sim::parse_candump_line(line, out, iface, sizeof iface));
  STRCMP_EQUAL("vcan0", iface);
  LONGS_EQUAL(0x7FF, out.id);
  LONGS_EQUAL(8, out.dlc);
  MEMCMP_EQUAL(in.data, out.data, 8);
  CHECK_EQUAL(3'141'592'000LL, out.timestamp_ns);
  CHECK_FALSE(out.extended);
}

TEST(Candump, RejectsMalformedLines) {
  hal::CanFrame f;
  const char* bad[] = {"",
                       "1.5 vcan0 190#00",
                       "(1.5) vcan0 190#00",                       // micros must have 6 digits
                       "(1.500000) vcan0 19#00",                   // 2-digit ID
                       "(1.500000) vcan0 800#00",                  // 11-bit ID out of range
                       "(1.500000) vcan0 190#0",                   // odd hex
                       "(1.500000) vcan0 190#001122334455667788",  // 9 bytes
                       "(1.500000) vcan0 190##0011",               // CAN FD
                       "(1.500000) vcan0 190#R",                   // remote
                       "(1.500000) vcan0 190#00 junk",
                       "(1.500000)vcan0 190#00"};
  for (const char* line : bad) CHECK_FALSE_TEXT(hal::sim::parse_candump_line(line, f), line);
}

TEST(Candump, BusWritesTheLogAndReadsTimedCommands) {
  const std::string log = std::string(AARVIS_TEST_TMP) + "/can_test.log";
  const std::string input = std::string(AARVIS_TEST_TMP) + "/can_in.log";
  {
    std::ofstream o(input);
    o << "(0.010000) vcan0 1A0#0102\n"
      << "garbage line\n"
      << "(0.050000) vcan0 1A0#03\n";
  }
  hal::sim::LockStepClock clock(5'000'000'000);
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  // A regular file is checked whole at init: the garbage line is named.
  CHECK_FALSE(bus.open("vcan0", log.c_str(), input.c_str(), err));
  STRCMP_CONTAINS("can_in.log:2: malformed candump line", err.c_str());
  // From a FIFO (read as it comes) a malformed line is skipped and counted.
  const std::string fifo = std::string(AARVIS_TEST_TMP) + "/can_in.fifo";
  (void)::unlink(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  CHECK_TEXT(bus.open("vcan0", log.c_str(), fifo.c_str(), err), err.c_str());
  {
    std::ofstream o(fifo);
    o << "(0.010000) vcan0 1A0#0102\n"
      << "garbage line\n"
      << "(0.050000) vcan0 1A0#03\n";
  }
  hal::CanFrame rx;
  CHECK_FALSE(bus.receive(rx));  // t = 0: the first command is due at 10 ms
  clock.advance(20'000'000);
  CHECK_TRUE(bus.receive(rx));
  LONGS_EQUAL(0x1A0, rx.id);
  LONGS_EQUAL(2, rx.dlc);
  // stamped on the board clock (5 s at open + 10 ms), not the log's 10 ms
  CHECK_EQUAL(5'010'000'000LL, rx.timestamp_ns);
  LONGS_EQUAL(2, rx.data[1]);
  CHECK_FALSE(bus.receive(rx));  // the garbage line is counted; the next is due at 50 ms
  LONGS_EQUAL(1, bus.status().error_frames);
  clock.advance(40'000'000);
  CHECK_TRUE(bus.receive(rx));
  LONGS_EQUAL(3, rx.data[0]);

  hal::CanFrame tx;
  tx.id = 0x180;
  tx.dlc = 2;
  tx.data[0] = 0xAB;
  tx.data[1] = 0xCD;
  {
    aarvis::test::AllocGuard g;
    for (int i = 0; i < 100; ++i) CHECK_TRUE(bus.send(tx) == hal::CanTxResult::Sent);
    LONGS_EQUAL(0, g.allocations());
  }
  bus.inject_tx_queue_full(2);
  CHECK_TRUE(bus.send(tx) == hal::CanTxResult::QueueFull);
  CHECK_TRUE(bus.status().tx_queue_full);
  CHECK_TRUE(bus.send(tx) == hal::CanTxResult::QueueFull);
  CHECK_TRUE(bus.send(tx) == hal::CanTxResult::Sent);
  LONGS_EQUAL(101, bus.status().tx_frames);
  LONGS_EQUAL(2, bus.status().tx_dropped);
  bus.close();

  std::ifstream in(log);
  std::string first;
  std::getline(in, first);
  STRCMP_EQUAL("(0.060000) vcan0 180#ABCD", first.c_str());
  int lines = 1;
  std::string l;
  while (std::getline(in, l)) ++lines;
  LONGS_EQUAL(101, lines);
}

TEST(Candump, CommandInputOutOfTimeOrderIsAnInitError) {
  const std::string input = std::string(AARVIS_TEST_TMP) + "/can_in_order.log";
  std::ofstream(input) << "# comment\n(0.050000) vcan0 307#00\n(0.010000) vcan0 307#00\n";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("vcan0", nullptr, input.c_str(), err));
  STRCMP_CONTAINS("can_in_order.log:3: time goes backwards", err.c_str());
}

TEST(Candump, UnwritableLogIsAnInitError) {
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("vcan0", "/nonexistent-dir/x.log", nullptr, err));
  STRCMP_CONTAINS("/nonexistent-dir/x.log", err.c_str());
}

namespace {
int count_lines(const std::string& path) {
  std::ifstream in(path);
  std::string l;
  int n = 0;
  while (std::getline(in, l)) ++n;
  return n;
}
}  // namespace

TEST(Candump, LockStepWaitsForTheLogWriterAndLosesNoLine) {
  const std::string log = std::string(AARVIS_TEST_TMP) + "/can_burst_lockstep.log";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", log.c_str(), nullptr, err, true), err.c_str());
  hal::CanFrame tx;
  tx.id = 0x180;
  tx.dlc = 8;
  // Three rings' worth in one burst: faster than the writer drains.
  const int n = 3 * static_cast<int>(hal::sim::CandumpCanBus::kLogSlots);
  int sent = 0;
  for (int i = 0; i < n; ++i) {
    tx.data[0] = static_cast<std::uint8_t>(i);
    if (bus.send(tx) == hal::CanTxResult::Sent) ++sent;
  }
  LONGS_EQUAL(n, sent);
  LONGS_EQUAL(0, bus.log_overflows());
  bus.flush();
  LONGS_EQUAL(n, count_lines(log));  // flush() waited for the writer
  bus.close();
  std::ifstream in(log);
  std::string line;
  for (int i = 0; i < n && std::getline(in, line); ++i) {
    hal::CanFrame f;
    CHECK_TRUE(hal::sim::parse_candump_line(line.c_str(), f));
    LONGS_EQUAL(i & 0xFF, f.data[0]);  // in send order
  }
}

TEST(Candump, RealTimeNeverWaitsAFullLogRingIsAFullTxQueue) {
  const std::string log = std::string(AARVIS_TEST_TMP) + "/can_burst_rt.log";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", log.c_str(), nullptr, err, false), err.c_str());
  hal::CanFrame tx;
  tx.id = 0x181;
  tx.dlc = 8;
  const int n = 3 * static_cast<int>(hal::sim::CandumpCanBus::kLogSlots);
  int sent = 0;
  int full = 0;
  for (int i = 0; i < n; ++i) {
    const hal::CanTxResult r = bus.send(tx);
    if (r == hal::CanTxResult::Sent) ++sent;
    if (r == hal::CanTxResult::QueueFull) ++full;
  }
  // Whatever the writer managed meanwhile: every frame is either in the log
  // or refused and counted, none reported sent and lost.
  LONGS_EQUAL(n, sent + full);
  LONGS_EQUAL(static_cast<long>(full), static_cast<long>(bus.log_overflows()));
  LONGS_EQUAL(static_cast<long>(full), static_cast<long>(bus.status().tx_dropped));
  CHECK(sent >= static_cast<int>(hal::sim::CandumpCanBus::kLogSlots));
  bus.close();
  LONGS_EQUAL(sent, count_lines(log));
}

// ---- issue 19: a log that could not be written, inputs it used to misread ----

namespace {
hal::CanFrame tx_frame(int i) {
  hal::CanFrame tx;
  tx.id = 0x180;
  tx.dlc = 8;
  tx.data[0] = static_cast<std::uint8_t>(i);
  return tx;
}
std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Candump, AFullDiskLosesLinesAndTheCountersSaySo) {
  // /dev/full: every write fails with ENOSPC (a full disk). The run used to
  // end with "CAN log written" and nothing in it.
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", "/dev/full", nullptr, err), err.c_str());
  for (int i = 0; i < 10; ++i) CHECK_TRUE(bus.send(tx_frame(i)) == hal::CanTxResult::Sent);
  {
    aarvis::test::AllocGuard g;  // the loop's last call: no allocation
    CHECK_FALSE(bus.finish_log());
    LONGS_EQUAL(0, g.allocations());
  }
  const hal::sim::CanLogCounters c = bus.log_counters();
  LONGS_EQUAL(10, c.lines_queued);
  LONGS_EQUAL(0, c.lines_written);
  LONGS_EQUAL(10, c.lines_lost);
  LONGS_EQUAL(ENOSPC, c.error_number);
  CHECK_FALSE(c.complete());
}

TEST(Candump, ANearlyFullDiskKeepsTheWholeLinesAndCountsTheRest) {
  // A file size limit stands for a nearly full disk: writes succeed up to it,
  // then fail (EFBIG). The file keeps only whole lines, the rest is counted.
  // The limit is set before the log opens, so the writer thread never writes
  // without it (it drains on its own every 20 ms).
  const std::string log = std::string(AARVIS_TEST_TMP) + "/can_fsize.log";
  constexpr rlim_t kLimit = 1000;  // bytes: 26 lines of 38 and a part of one
  rlimit old{};
  CHECK_EQUAL(0, ::getrlimit(RLIMIT_FSIZE, &old));
  rlimit small = old;
  small.rlim_cur = kLimit;
  void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  CHECK_EQUAL(0, ::setrlimit(RLIMIT_FSIZE, &small));
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  const bool opened = bus.open("vcan0", log.c_str(), nullptr, err);
  constexpr int kLines = 100;
  std::string expected;
  for (int i = 0; opened && i < kLines; ++i) {
    (void)bus.send(tx_frame(i));
    char line[80];
    (void)hal::sim::format_candump_line(tx_frame(i), 0, "vcan0", line, sizeof line);
    expected += line;
  }
  const bool complete = bus.finish_log();
  CHECK_EQUAL(0, ::setrlimit(RLIMIT_FSIZE, &old));
  (void)std::signal(SIGXFSZ, old_handler);

  CHECK_TEXT(opened, err.c_str());
  CHECK_FALSE(complete);
  const std::size_t line_len = expected.find('\n') + 1;
  const auto whole = static_cast<long>(kLimit / line_len);
  const hal::sim::CanLogCounters c = bus.log_counters();
  LONGS_EQUAL(kLines, c.lines_queued);
  LONGS_EQUAL(whole, c.lines_written);
  LONGS_EQUAL(kLines - whole, c.lines_lost);
  LONGS_EQUAL(EFBIG, c.error_number);
  // Cut back to the last whole line: what is there reads back cleanly.
  const std::string text = read_all(log);
  LONGS_EQUAL(whole * static_cast<long>(line_len), static_cast<long>(text.size()));
  STRCMP_EQUAL(expected.substr(0, text.size()).c_str(), text.c_str());
}

TEST(Candump, ACompleteLogSaysComplete) {
  const std::string log = std::string(AARVIS_TEST_TMP) + "/can_complete.log";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", log.c_str(), nullptr, err), err.c_str());
  for (int i = 0; i < 5; ++i) (void)bus.send(tx_frame(i));
  CHECK_TRUE(bus.finish_log());
  LONGS_EQUAL(5, bus.log_counters().lines_written);
  LONGS_EQUAL(0, bus.log_counters().lines_lost);
  LONGS_EQUAL(5, count_lines(log));
}

TEST(Candump, ALogFifoWithoutAReaderIsAnInitErrorNotAHang) {
  const std::string fifo = std::string(AARVIS_TEST_TMP) + "/can_log.fifo";
  (void)::unlink(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("vcan0", fifo.c_str(), nullptr, err));
  STRCMP_CONTAINS("can_log.fifo: cannot open the CAN log for writing (a FIFO with no reader)",
                  err.c_str());
}

TEST(Candump, TheLastInputLineNeedsNoNewline) {
  const std::string input = std::string(AARVIS_TEST_TMP) + "/can_in_no_newline.log";
  std::ofstream(input) << "(0.010000) vcan0 1A0#01\n(0.020000) vcan0 1A0#02";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", nullptr, input.c_str(), err), err.c_str());
  clock.advance(30'000'000);
  hal::CanFrame rx;
  CHECK_TRUE(bus.receive(rx));
  LONGS_EQUAL(1, rx.data[0]);
  CHECK_TRUE(bus.receive(rx));  // used to be dropped ("accepted 1")
  LONGS_EQUAL(2, rx.data[0]);
  CHECK_FALSE(bus.receive(rx));
  LONGS_EQUAL(0, bus.status().error_frames);
}

TEST(Candump, AnInputThatIsNeitherAFileNorAFifoIsRefused) {
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("vcan0", nullptr, AARVIS_TEST_TMP, err));
  STRCMP_CONTAINS("the CAN input is a directory, not a regular file or a FIFO", err.c_str());
  CHECK_FALSE(bus.open("vcan0", nullptr, "/dev/null", err));
  STRCMP_CONTAINS("/dev/null: the CAN input is a character device", err.c_str());
}

TEST(Candump, AFrameOnAnotherInterfaceIsNotForThisBus) {
  const std::string input = std::string(AARVIS_TEST_TMP) + "/can_in_iface.log";
  std::ofstream(input) << "(0.010000) vcan0 1A0#01\n(0.020000) can1 1A0#02\n";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("vcan0", nullptr, input.c_str(), err));
  STRCMP_CONTAINS("can_in_iface.log:2: frame on interface 'can1', but this bus is 'vcan0'",
                  err.c_str());
  // The same lines from a FIFO: the can1 frame is skipped and counted.
  const std::string fifo = std::string(AARVIS_TEST_TMP) + "/can_in_iface.fifo";
  (void)::unlink(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  CHECK_TEXT(bus.open("vcan0", nullptr, fifo.c_str(), err), err.c_str());
  std::ofstream(fifo) << "(0.010000) vcan0 1A0#01\n(0.020000) can1 1A0#02\n";
  clock.advance(30'000'000);
  hal::CanFrame rx;
  CHECK_TRUE(bus.receive(rx));
  CHECK_FALSE(bus.receive(rx));
  LONGS_EQUAL(1, bus.status().error_frames);
  LONGS_EQUAL(1, bus.status().rx_frames);
}

TEST(Candump, AByteOrderMarkAndIndentedCommentsAreSkipped) {
  const std::string input = std::string(AARVIS_TEST_TMP) + "/can_in_bom.log";
  std::ofstream(input) << "\xEF\xBB\xBF# from an editor\n  # indented comment\n\t\n"
                       << "(0.010000) vcan0 1A0#01\n";
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_TEXT(bus.open("vcan0", nullptr, input.c_str(), err), err.c_str());
  clock.advance(20'000'000);
  hal::CanFrame rx;
  CHECK_TRUE(bus.receive(rx));
  LONGS_EQUAL(1, rx.data[0]);
  LONGS_EQUAL(0, bus.status().error_frames);
  // The same on a frame line: the mark is not part of the timestamp.
  std::ofstream(input) << "\xEF\xBB\xBF(0.010000) vcan0 1A0#05\n";
  hal::sim::CandumpCanBus bus2(clock);
  CHECK_TEXT(bus2.open("vcan0", nullptr, input.c_str(), err), err.c_str());
}

TEST(Candump, AnInterfaceNameIsNeverCut) {
  hal::sim::LockStepClock clock;
  hal::sim::CandumpCanBus bus(clock);
  io::ErrorText err;
  CHECK_FALSE(bus.open("abcdefghijklmnop", nullptr, nullptr, err));
  STRCMP_CONTAINS("'abcdefghijklmnop' is not 1 .. 15 characters", err.c_str());
}
