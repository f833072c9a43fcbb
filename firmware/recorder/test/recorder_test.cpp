// The recorder on fake devices: what a cycle's taps keep reads back intact;
// a full ring drops and counts; segments rotate and the oldest go first; a
// segment cut mid-record or with a flipped byte is named, the records
// before it intact.
#include <dirent.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "aarvis/recorder/reader.hpp"
#include "aarvis/recorder/recorder.hpp"
#include "alloc_guard.hpp"

#include <CppUTest/TestHarness.h>

using namespace aarvis;
using namespace aarvis::recorder;

namespace {

constexpr int kW = 64;
constexpr int kH = 48;

class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return t += 1000; }
  void sleep_until(std::int64_t t_ns) noexcept override { t = t_ns; }
  mutable std::int64_t t = 0;
};

class FakeCamera final : public hal::Camera {
 public:
  hal::CameraStatus start() noexcept override { return hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t) noexcept override {
    ++seq;
    for (int i = 0; i < kW * kH; ++i) px[i] = static_cast<std::uint8_t>(i * 7 + seq);
    out.luma = px;
    out.width = kW;
    out.height = kH;
    out.stride_bytes = kW;
    out.pixel_step = 1;
    out.sequence = seq;
    out.exposure_ns = seq * 100;
    return hal::CameraStatus::Ok;
  }
  void release(const hal::Frame&) noexcept override {}
  hal::CameraCounters counters() const noexcept override { return {}; }
  std::uint8_t px[kW * kH] = {};
  std::uint32_t seq = 0;
};

class FakeCan final : public hal::CanBus {
 public:
  hal::CanTxResult send(const hal::CanFrame&) noexcept override { return hal::CanTxResult::Sent; }
  bool receive(hal::CanFrame&) noexcept override { return false; }
  hal::CanStatus status() const noexcept override { return {}; }
};

class FakeHealth final : public hal::Health {
 public:
  void kick_watchdog() noexcept override {}
  void set_healthy(bool) noexcept override {}
};

std::string fresh_dir(const char* name) {
  const std::string d = std::string(AARVIS_TEST_TMP) + "/" + name;
  (void)std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

std::vector<std::string> segments(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (const dirent* e = readdir(d)) {
    std::uint32_t r = 0;
    std::uint32_t s = 0;
    if (parse_segment_name(e->d_name, r, s)) out.push_back(dir + "/" + e->d_name);
  }
  closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

struct Rig {
  FakeClock clock;
  FakeCamera camera;
  FakeCan can;
  FakeHealth health;
  Recorder rec;

  bool open(const std::string& dir, int slots, int segment_mb = 8, int total_mb = 64,
            Mode mode = Mode::Full, bool record_at_start = true) {
    RecorderConfig c;
    c.enabled = true;
    c.record_at_start = record_at_start;
    c.mode = mode;
    (void)std::snprintf(c.dir, sizeof c.dir, "%s", dir.c_str());
    c.ring_slots = slots;
    c.segment_mb = segment_mb;
    c.total_mb = total_mb;
    RunInfo info;
    info.build_id = "test-build";
    info.config_hash = 0x1234;
    info.board = "host-sim";
    info.width = kW;
    info.height = kH;
    io::ErrorText e;
    const bool ok = rec.open(c, info, e);
    if (!ok) FAIL(e.c_str());
    return ok;
  }
  // One cycle as the executive does it: clock, acquire, release, sends;
  // then, as the firmware's loop does after exec.step(), the record command
  // accepted in it (Start / Stop), before end_cycle().
  void cycle(std::uint64_t k, executive::RecordCommand cmd = executive::RecordCommand::None) {
    hal::Board b = rec.tap(hal::Board{clock, camera, can, health});  // the same taps each time
    rec.begin_cycle();
    (void)b.clock.now_ns();
    hal::Frame f;
    (void)b.camera.acquire_latest(f, 0);
    b.camera.release(f);
    hal::CanFrame cf;
    cf.id = 0x100;
    cf.dlc = 8;
    cf.data[0] = static_cast<std::uint8_t>(k);
    (void)b.can.send(cf);
    hal::CanFrame in;
    (void)b.can.receive(in);
    executive::CycleRecord r;
    r.index = k;
    r.frame_sequence = camera.seq;
    if (cmd == executive::RecordCommand::Start) (void)rec.start();
    if (cmd == executive::RecordCommand::Stop) rec.stop();
    rec.end_cycle(r, 0);
  }
};

// Whether this process holds `path` open (the writer's segment file).
bool held_open(const std::string& path) {
  char want[PATH_MAX];
  if (realpath(path.c_str(), want) == nullptr) return false;
  DIR* d = opendir("/proc/self/fd");
  bool found = false;
  while (const dirent* e = d != nullptr ? readdir(d) : nullptr) {
    char link[PATH_MAX] = {};
    const std::string fd = std::string("/proc/self/fd/") + e->d_name;
    const ssize_t n = readlink(fd.c_str(), link, sizeof link - 1);
    if (n > 0 && std::strcmp(link, want) == 0) found = true;
  }
  if (d != nullptr) closedir(d);
  return found;
}

// The writer has written n records (it polls every 2 ms; bounded wait).
bool wait_written(const Recorder& rec, std::uint32_t n) {
  for (int i = 0; i < 5000 && rec.counters().written < n; ++i) usleep(1000);
  return rec.counters().written >= n;
}

alignas(8) std::uint8_t g_buf[kMaxPayload];

// Reads every record of a segment; returns the last status.
ReadStatus read_all(const std::string& path, int& cycles, SegmentReader& r) {
  io::ErrorText e;
  CHECK_TRUE(r.open(path.c_str(), e));
  SegmentHeader h;
  CHECK_TRUE_TEXT(r.read_header(h, e), e.c_str());
  cycles = 0;
  for (;;) {
    RecordFrame fr;
    const ReadStatus s = r.next(fr, g_buf, sizeof g_buf);
    if (s != ReadStatus::Ok) return s;
    ++cycles;
  }
}

void copy_file(const std::string& from, const std::string& to, long cut, long flip) {
  std::FILE* in = std::fopen(from.c_str(), "rb");
  std::vector<unsigned char> b;
  int c = 0;
  while ((c = std::fgetc(in)) != EOF) b.push_back(static_cast<unsigned char>(c));
  std::fclose(in);
  if (cut >= 0) b.resize(static_cast<std::size_t>(cut));
  if (flip >= 0) b[static_cast<std::size_t>(flip)] ^= 0x40;
  std::FILE* out = std::fopen(to.c_str(), "wb");
  std::fwrite(b.data(), 1, b.size(), out);
  std::fclose(out);
}

constexpr long kRecordBytes = sizeof(RecordFrame) + sizeof(CycleEntry) + kW * kH;
constexpr long kHeaderBytes = sizeof(RecordFrame) + sizeof(SegmentHeader);

}  // namespace

TEST_GROUP(Recorder){};

TEST(Recorder, EveryCycleReadsBackWithItsInputsPixelsAndSends) {
  const std::string dir = fresh_dir("rec_roundtrip");
  Rig rig;
  rig.open(dir, 32);  // the test's loop outruns the writer: a ring for all 20
  rig.cycle(1);  // the taps are made by the first tap() (init, in the firmware)
  {
    test::AllocGuard guard;  // the flight thread's share allocates nothing
    for (std::uint64_t k = 2; k <= 20; ++k) rig.cycle(k);
    LONGS_EQUAL(0, guard.allocations());
  }
  rig.rec.close();
  const RecorderCounters c = rig.rec.counters();
  LONGS_EQUAL(20, c.offered);
  LONGS_EQUAL(0, c.dropped);
  LONGS_EQUAL(20, c.written);
  const std::vector<std::string> segs = segments(dir);
  LONGS_EQUAL(1, segs.size());
  SegmentReader r;
  io::ErrorText e;
  CHECK_TRUE(r.open(segs[0].c_str(), e));
  SegmentHeader h;
  CHECK_TRUE(r.read_header(h, e));
  STRCMP_EQUAL("test-build", h.build_id);
  LONGS_EQUAL(kW, h.width);
  for (std::uint64_t k = 1; k <= 20; ++k) {
    RecordFrame fr;
    LONGS_EQUAL(static_cast<int>(ReadStatus::Ok), static_cast<int>(r.next(fr, g_buf, sizeof g_buf)));
    CycleEntry ce;
    std::memcpy(&ce, g_buf, sizeof ce);
    LONGS_EQUAL(k, ce.index);
    LONGS_EQUAL(k, ce.sequence);
    LONGS_EQUAL(1, ce.can_tx);
    LONGS_EQUAL(k, ce.tx[0].data[0]);
    LONGS_EQUAL(1, ce.can_rx);
    LONGS_EQUAL(0, ce.rx[0].result);  // the empty answer is kept too
    LONGS_EQUAL(1, ce.clock_reads);
    CHECK_TRUE((ce.flags & kFlagPixels) != 0);
    LONGS_EQUAL(kW * kH, ce.pixel_bytes);
    LONGS_EQUAL(static_cast<std::uint8_t>(5 * 7 + k), g_buf[sizeof ce + 5]);
  }
  RecordFrame fr;
  LONGS_EQUAL(static_cast<int>(ReadStatus::End), static_cast<int>(r.next(fr, g_buf, sizeof g_buf)));
}

TEST(Recorder, AFullRingDropsTheCycleAndCountsIt) {
  const std::string dir = fresh_dir("rec_full");
  Rig rig;
  rig.open(dir, 4);
  rig.rec.pause_writer(true);  // a disk that does not answer
  for (std::uint64_t k = 1; k <= 10; ++k) rig.cycle(k);
  LONGS_EQUAL(6, rig.rec.dropped());
  rig.rec.pause_writer(false);
  rig.rec.close();
  LONGS_EQUAL(4, rig.rec.counters().written);
}

TEST(Recorder, SegmentsAreCappedAndTheOldestGoFirst) {
  const std::string dir = fresh_dir("rec_cap");
  {
    Rig rig;
    rig.open(dir, 1024, 1, 3);  // 1 MiB segments, 3 MiB in all; a ring that never fills
    for (std::uint64_t k = 1; k <= 1000; ++k) rig.cycle(k);  // ~4.7 KiB a record: ~4.5 MiB
    LONGS_EQUAL(0, rig.rec.dropped());
    rig.rec.close();
    CHECK_TRUE(rig.rec.counters().segments >= 4);
    CHECK_TRUE(rig.rec.counters().segments_deleted >= 2);
  }
  std::uint64_t total = 0;
  const std::vector<std::string> segs = segments(dir);
  for (const std::string& s : segs) {
    struct stat st {};
    stat(s.c_str(), &st);
    CHECK_TRUE(st.st_size <= 1024 * 1024);
    total += static_cast<std::uint64_t>(st.st_size);
  }
  CHECK_TRUE(total <= 3U * 1024U * 1024U);
  // The newest segment is kept, the first is gone; a second run numbers on.
  CHECK_TRUE(segs.back().find("run-000001-seg-") != std::string::npos);
  CHECK_TRUE(segs.front().find("seg-000001.arec") == std::string::npos);
  Rig again;
  again.open(dir, 4);
  LONGS_EQUAL(2, again.rec.counters().run);
}

TEST(Recorder, ASegmentCutMidRecordIsTruncatedAtThatRecordTheOnesBeforeIntact) {
  const std::string dir = fresh_dir("rec_cut");
  Rig rig;
  rig.open(dir, 16);
  for (std::uint64_t k = 1; k <= 10; ++k) rig.cycle(k);
  rig.rec.close();
  const std::string seg = segments(dir)[0];
  const std::string cut = dir + "/cut.arec";
  // Cut in the middle of cycle record 7 (record 0 is the header).
  const long at = kHeaderBytes + 6 * kRecordBytes + 1000;
  copy_file(seg, cut, at, -1);
  SegmentReader r;
  int cycles = 0;
  const ReadStatus s = read_all(cut, cycles, r);
  LONGS_EQUAL(static_cast<int>(ReadStatus::Truncated), static_cast<int>(s));
  LONGS_EQUAL(6, cycles);
  io::ErrorText e;
  r.describe(s, e);
  char want[128];
  std::snprintf(want, sizeof want, "truncated at record 7, byte %ld", kHeaderBytes + 6 * kRecordBytes);
  STRCMP_CONTAINS(want, e.c_str());
  // Cut inside a record's 16-byte frame: truncated too, never read as data.
  copy_file(seg, cut, kHeaderBytes + 2 * kRecordBytes + 5, -1);
  SegmentReader r2;
  LONGS_EQUAL(static_cast<int>(ReadStatus::Truncated), static_cast<int>(read_all(cut, cycles, r2)));
  LONGS_EQUAL(2, cycles);
}

TEST(Recorder, AFlippedByteIsACrcErrorNamedWithItsOffset) {
  const std::string dir = fresh_dir("rec_flip");
  Rig rig;
  rig.open(dir, 16);
  for (std::uint64_t k = 1; k <= 10; ++k) rig.cycle(k);
  rig.rec.close();
  const std::string seg = segments(dir)[0];
  const std::string bad = dir + "/flip.arec";
  const long rec4 = kHeaderBytes + 3 * kRecordBytes;
  copy_file(seg, bad, -1, rec4 + 16 + 500);
  SegmentReader r;
  int cycles = 0;
  const ReadStatus s = read_all(bad, cycles, r);
  LONGS_EQUAL(static_cast<int>(ReadStatus::CrcError), static_cast<int>(s));
  LONGS_EQUAL(3, cycles);
  io::ErrorText e;
  r.describe(s, e);
  char want[96];
  std::snprintf(want, sizeof want, "record 4 at byte %ld: CRC error", rec4);
  STRCMP_CONTAINS(want, e.c_str());
  // A flipped byte in a frame's magic: no record marker, named too.
  copy_file(seg, bad, -1, rec4 + 1);
  SegmentReader r2;
  LONGS_EQUAL(static_cast<int>(ReadStatus::BadMagic), static_cast<int>(read_all(bad, cycles, r2)));
}

TEST(Recorder, RoiModeKeepsTheCropAtTheRoiAndTheFrameDecimated) {
  const std::string dir = fresh_dir("rec_roi");
  Rig rig;
  rig.open(dir, 8, 8, 64, Mode::Roi);
  const tracker::RoiF roi{10.5F, 6.0F, 12.0F, 8.2F};  // x 10..23, y 6..15 after rounding out
  rig.rec.set_roi_source(&roi);
  rig.cycle(1);
  rig.rec.close();
  SegmentReader r;
  io::ErrorText e;
  CHECK_TRUE(r.open(segments(dir)[0].c_str(), e));
  SegmentHeader h;
  CHECK_TRUE(r.read_header(h, e));
  LONGS_EQUAL(static_cast<int>(Mode::Roi), h.mode);
  RecordFrame fr;
  LONGS_EQUAL(static_cast<int>(ReadStatus::Ok), static_cast<int>(r.next(fr, g_buf, sizeof g_buf)));
  CycleEntry ce;
  std::memcpy(&ce, g_buf, sizeof ce);
  LONGS_EQUAL(10, ce.roi_x);
  LONGS_EQUAL(6, ce.roi_y);
  LONGS_EQUAL(13, ce.roi_w);
  LONGS_EQUAL(9, ce.roi_h);
  LONGS_EQUAL(kW / 4, ce.dec_w);
  LONGS_EQUAL(kH / 4, ce.dec_h);
  LONGS_EQUAL(13 * 9 + (kW / 4) * (kH / 4), ce.pixel_bytes);
  const std::uint8_t* px = g_buf + sizeof ce;
  auto frame_px = [](int x, int y) { return static_cast<std::uint8_t>((y * kW + x) * 7 + 1); };
  LONGS_EQUAL(frame_px(10, 6), px[0]);                 // the crop's first pixel
  LONGS_EQUAL(frame_px(22, 14), px[13 * 9 - 1]);       // its last
  LONGS_EQUAL(frame_px(4 * 3, 4 * 2), px[13 * 9 + 2 * (kW / 4) + 3]);  // decimated (3, 2)
}

TEST(Recorder, AWriteErrorLosesCountedRecordsAndNoBurstOfSegments) {
  const std::string dir = fresh_dir("rec_fsize");
  Rig rig;
  rig.open(dir, 64);
  // A disk that fills after ~10 records: a file size limit (EFBIG, not SIGXFSZ).
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  rlimit lim = old;
  lim.rlim_cur = 50'000;
  setrlimit(RLIMIT_FSIZE, &lim);
  for (std::uint64_t k = 1; k <= 40; ++k) rig.cycle(k);
  rig.rec.close();
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  const RecorderCounters c = rig.rec.counters();
  LONGS_EQUAL(0, c.dropped);
  CHECK_TRUE(c.written >= 5 && c.written <= 12);
  LONGS_EQUAL(40, c.written + c.write_errors);  // every record written or counted lost
  CHECK_TRUE(c.last_errno != 0);
  // One segment, not one per failed record; what it holds reads back intact.
  const std::vector<std::string> segs = segments(dir);
  LONGS_EQUAL(1, segs.size());
  SegmentReader r;
  int cycles = 0;
  const ReadStatus st = read_all(segs[0], cycles, r);
  LONGS_EQUAL(c.written, cycles);
  CHECK_TRUE(st == ReadStatus::Truncated || st == ReadStatus::End);
}

TEST(Recorder, AFolderThatIsAFileIsRefusedNamed) {
  const std::string dir = fresh_dir("rec_file");
  std::FILE* f = std::fopen(dir.c_str(), "w");
  std::fclose(f);
  Recorder rec;
  RecorderConfig c;
  c.enabled = true;
  (void)std::snprintf(c.dir, sizeof c.dir, "%s", dir.c_str());
  RunInfo info;
  info.width = kW;
  info.height = kH;
  io::ErrorText e;
  CHECK_FALSE(rec.open(c, info, e));
  STRCMP_CONTAINS("recorder.dir", e.c_str());
  STRCMP_CONTAINS("not a writable directory", e.c_str());
}

using executive::RecordCommand;

// record_at_start = false: nothing until a record-start; a record-stop keeps
// its cycle as the last record and the writer closes the segment then (not
// at close()): complete and synced, it reads back intact; the next start
// opens a new segment of the same run, its first record flagged; a start
// while recording and a stop while stopped change nothing.
TEST(Recorder, StartAndStopByCommandMakeOneIntactSegmentPerRecordingSpell) {
  const std::string dir = fresh_dir("rec_cmd");
  Rig rig;
  rig.open(dir, 32, 8, 64, Mode::Full, false);
  CHECK_TRUE(rig.rec.state() == RecorderState::Stopped);
  for (std::uint64_t k = 1; k <= 4; ++k) rig.cycle(k);
  rig.cycle(5, RecordCommand::Start);  // accepted in cycle 5: records from 6
  CHECK_TRUE(rig.rec.state() == RecorderState::Recording);
  {
    test::AllocGuard guard;  // starting and stopping allocate nothing
    for (std::uint64_t k = 6; k <= 9; ++k) {
      rig.cycle(k, k == 7 ? RecordCommand::Start : RecordCommand::None);  // again: no effect
    }
    rig.cycle(10, RecordCommand::Stop);  // cycle 10 is the last record
    LONGS_EQUAL(0, guard.allocations());
  }
  CHECK_TRUE(rig.rec.state() == RecorderState::Stopped);
  CHECK_TRUE(wait_written(rig.rec, 5));
  std::vector<std::string> segs = segments(dir);
  LONGS_EQUAL(1, segs.size());
  for (int i = 0; i < 5000 && held_open(segs[0]); ++i) usleep(1000);
  CHECK_FALSE_TEXT(held_open(segs[0]), "the stopped segment is still open");
  for (std::uint64_t k = 11; k <= 14; ++k) {
    rig.cycle(k, k == 12 ? RecordCommand::Stop : RecordCommand::None);  // stopped: no effect
  }
  rig.cycle(15, RecordCommand::Start);
  for (std::uint64_t k = 16; k <= 18; ++k) rig.cycle(k);
  rig.rec.close();
  const RecorderCounters c = rig.rec.counters();
  LONGS_EQUAL(2, c.starts);
  LONGS_EQUAL(1, c.stops);
  LONGS_EQUAL(8, c.offered);
  LONGS_EQUAL(8, c.written);
  LONGS_EQUAL(2, c.segments);
  segs = segments(dir);
  LONGS_EQUAL(2, segs.size());
  const std::uint64_t first[2] = {6, 16};
  const std::uint64_t last[2] = {10, 18};
  for (int s = 0; s < 2; ++s) {
    SegmentReader r;
    io::ErrorText e;
    CHECK_TRUE(r.open(segs[static_cast<std::size_t>(s)].c_str(), e));
    SegmentHeader h;
    CHECK_TRUE(r.read_header(h, e));
    LONGS_EQUAL(1, h.run);  // one run, a segment per spell
    LONGS_EQUAL(s + 1, h.segment);
    for (std::uint64_t k = first[s]; k <= last[s]; ++k) {
      RecordFrame fr;
      LONGS_EQUAL(static_cast<int>(ReadStatus::Ok), static_cast<int>(r.next(fr, g_buf, sizeof g_buf)));
      CycleEntry ce;
      std::memcpy(&ce, g_buf, sizeof ce);
      LONGS_EQUAL(k, ce.index);
      LONGS_EQUAL(k, ce.recorded);  // the firmware's cycle number: the gap shows
      LONGS_EQUAL(k == first[s] ? 1 : 0, (ce.flags & kFlagRecordStart) != 0 ? 1 : 0);
      LONGS_EQUAL(kW * kH, ce.pixel_bytes);
    }
    RecordFrame fr;
    LONGS_EQUAL(static_cast<int>(ReadStatus::End), static_cast<int>(r.next(fr, g_buf, sizeof g_buf)));
  }
}

// [recorder] enabled = false: no ring, so a record-start is refused (the
// link rejects the COMMAND as "no recorder"); a stop does nothing.
TEST(Recorder, ADisabledRecorderRefusesAStartAndAllocatesNothing) {
  Recorder rec;
  RecorderConfig c;  // enabled = false
  RunInfo info;
  info.width = kW;
  info.height = kH;
  io::ErrorText e;
  CHECK_TRUE(rec.open(c, info, e));
  CHECK_TRUE(rec.state() == RecorderState::Disabled);
  test::AllocGuard guard;
  CHECK_FALSE(rec.start());
  rec.stop();
  rec.begin_cycle();
  rec.end_cycle(executive::CycleRecord{}, 0);
  LONGS_EQUAL(0, guard.allocations());
  CHECK_TRUE(rec.state() == RecorderState::Disabled);
  LONGS_EQUAL(0, rec.counters().starts);
  STRCMP_EQUAL("disabled", to_string(rec.state()));
}
