#include "aarvis/hal/sim/scenario_camera.hpp"

#include <CppUTest/TestHarness.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

#include "aarvis/io/pgm.hpp"
#include "aarvis/hal/sim/lockstep_clock.hpp"
#include "alloc_guard.hpp"

using namespace aarvis;

namespace {
constexpr int kW = 16;
constexpr int kH = 8;
constexpr std::int64_t kFp = 16'666'667;  // 60 Hz

std::string make_scenario(const char* name, int frames) {
  const std::string dir = std::string(AARVIS_TEST_TMP) + "/" + name;
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/frames").c_str(), 0755);
  std::vector<std::uint8_t> px(kW * kH);
  for (int k = 0; k < frames; ++k) {
    std::memset(px.data(), k, px.size());
    char path[512];
    std::snprintf(path, sizeof path, "%s/frames/%06d.pgm", dir.c_str(), k);
    (void)::unlink(path);  // a FIFO or link left by an earlier run would block or redirect
    io::ErrorText err;
    CHECK_TRUE(io::write_pgm(path, imaging::ConstImageU8(px.data(), kW, kH), err) ==
               io::PgmStatus::Ok);
  }
  return dir;
}

hal::sim::ScenarioCameraConfig config_for(const std::string& dir) {
  hal::sim::ScenarioCameraConfig c;
  c.scenario_dir = dir.c_str();
  c.frame_rate_hz = 60.0;
  c.readout_ns = 4'000'000;
  c.width = kW;
  c.height = kH;
  return c;
}
}  // namespace

TEST_GROUP(ScenarioCamera){};

TEST(ScenarioCamera, PlaysNewestFrameWithExposureTimesAndSequence) {
  const std::string dir = make_scenario("cam_play", 10);
  hal::sim::LockStepClock clock(1'000'000'000);
  hal::sim::ScenarioCamera cam(clock);
  io::ErrorText err;
  CHECK_TEXT(cam.open(config_for(dir), err), err.c_str());
  LONGS_EQUAL(10, cam.frame_count());
  CHECK_TRUE(cam.start() == hal::CameraStatus::Ok);
  const std::int64_t t0 = clock.now_ns();

  hal::Frame f;
  // Before frame 0's readout, a zero timeout gives Timeout; a 5 ms one waits for it.
  CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Timeout);
  CHECK_TRUE(cam.acquire_latest(f, 5'000'000) == hal::CameraStatus::Ok);
  LONGS_EQUAL(0, f.sequence);
  CHECK_EQUAL(t0, f.exposure_ns);
  CHECK_EQUAL(t0 + 4'000'000, clock.now_ns());
  cam.release(f);

  // Three periods later: the newest is frame 3; frames 1 and 2 are skipped, not queued.
  clock.sleep_until(t0 + 3 * kFp + 5'000'000);
  CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Ok);
  LONGS_EQUAL(3, f.sequence);
  LONGS_EQUAL(3, f.luma[0]);
  LONGS_EQUAL(3, f.luma[kW * kH - 1]);
  CHECK_EQUAL(t0 + 50'000'000, f.exposure_ns);  // 3 / 60 s
  LONGS_EQUAL(2, cam.counters().stale_skipped);
  cam.release(f);

  // Asking again in the same instant: nothing newer.
  CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Timeout);
  CHECK_FALSE(cam.finished());

  // Past the end: the last frame once, then Timeout and finished.
  clock.sleep_until(t0 + 20 * kFp);
  CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Ok);
  LONGS_EQUAL(9, f.sequence);
  cam.release(f);
  CHECK_TRUE(cam.finished());
  CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Timeout);
  LONGS_EQUAL(2, cam.counters().frames == 3 ? 2 : 0);
}

TEST(ScenarioCamera, EveryFrameInLockStepAllocatesNothing) {
  const std::string dir = make_scenario("cam_alloc", 30);
  hal::sim::LockStepClock clock(1'000'000'000);
  hal::sim::ScenarioCamera cam(clock);
  io::ErrorText err;
  CHECK_TEXT(cam.open(config_for(dir), err), err.c_str());
  (void)cam.start();
  const std::int64_t t0 = clock.now_ns();
  aarvis::test::AllocGuard g;
  for (int k = 1; k <= 30; ++k) {
    clock.sleep_until(t0 + k * kFp);
    hal::Frame f;
    CHECK_TRUE(cam.acquire_latest(f, 0) == hal::CameraStatus::Ok);
    LONGS_EQUAL(k - 1, f.sequence);
    LONGS_EQUAL(k - 1, f.luma[5]);
    cam.release(f);
  }
  LONGS_EQUAL(0, g.allocations());
  LONGS_EQUAL(0, cam.counters().stale_skipped);
}

TEST(ScenarioCamera, InjectedTimeouts) {
  const std::string dir = make_scenario("cam_fault", 10);
  hal::sim::LockStepClock clock(1'000'000'000);
  hal::sim::ScenarioCamera cam(clock);
  io::ErrorText err;
  CHECK_TRUE(cam.open(config_for(dir), err));
  cam.set_faults(hal::sim::CameraFaults{2, 3});
  (void)cam.start();
  const std::int64_t t0 = clock.now_ns();
  int timeouts = 0;
  for (int k = 1; k <= 9; ++k) {
    clock.sleep_until(t0 + k * kFp);
    hal::Frame f;
    if (cam.acquire_latest(f, 0) == hal::CameraStatus::Ok) {
      cam.release(f);
    } else {
      ++timeouts;
    }
  }
  LONGS_EQUAL(3, timeouts);
}

TEST(ScenarioCamera, WrongSizeAndMissingFramesAreInitErrors) {
  const std::string dir = make_scenario("cam_size", 2);
  hal::sim::LockStepClock clock;
  hal::sim::ScenarioCamera cam(clock);
  io::ErrorText err;
  hal::sim::ScenarioCameraConfig c = config_for(dir);
  c.width = 640;
  c.height = 480;
  CHECK_FALSE(cam.open(c, err));
  STRCMP_CONTAINS("000000.pgm", err.c_str());
  STRCMP_CONTAINS("640x480", err.c_str());

  hal::sim::ScenarioCamera cam2(clock);
  const std::string missing = std::string(AARVIS_TEST_TMP) + "/no_such_scenario";
  c.scenario_dir = missing.c_str();
  CHECK_FALSE(cam2.open(c, err));
  STRCMP_CONTAINS("no frames", err.c_str());
}

// A gap, a link loop or a FIFO among the frames stops the run at init,
// naming the frame; before, the camera played the frames up to it and the
// run ended early without a word (or hung on the FIFO).
TEST(ScenarioCamera, GapLoopAndFifoAmongTheFramesAreInitErrorsNamingTheFrame) {
  const std::string dir = make_scenario("cam_gap", 6);
  const std::string f3 = dir + "/frames/000003.pgm";
  hal::sim::LockStepClock clock;
  io::ErrorText err;
  const hal::sim::ScenarioCameraConfig c = config_for(dir);
  (void)::unlink(f3.c_str());
  {
    hal::sim::ScenarioCamera cam(clock);
    CHECK_FALSE(cam.open(c, err));
    STRCMP_CONTAINS("frames/000003.pgm is missing, but 2 frame(s) numbered after it", err.c_str());
  }
  CHECK(::symlink("000003.pgm", f3.c_str()) == 0);  // a link to itself
  {
    hal::sim::ScenarioCamera cam(clock);
    CHECK_FALSE(cam.open(c, err));
    STRCMP_CONTAINS("000003.pgm: cannot open the PGM file (Too many levels of symbolic links)", err.c_str());
  }
  (void)::unlink(f3.c_str());
  CHECK(::mkfifo(f3.c_str(), 0600) == 0);
  {
    hal::sim::ScenarioCamera cam(clock);
    CHECK_FALSE(cam.open(c, err));
    STRCMP_CONTAINS("000003.pgm: the PGM file is a FIFO, not a regular file", err.c_str());
  }
  (void)::unlink(f3.c_str());
  // Frames numbered from 000001: frame 0 is named as missing.
  const std::string from1 = make_scenario("cam_from1", 3);
  (void)::unlink((from1 + "/frames/000000.pgm").c_str());
  {
    hal::sim::ScenarioCamera cam(clock);
    const hal::sim::ScenarioCameraConfig c1 = config_for(from1);
    CHECK_FALSE(cam.open(c1, err));
    STRCMP_CONTAINS("frames/000000.pgm is missing", err.c_str());
  }
}

TEST(ScenarioCamera, EveryFrameIsCheckedAtInitNotOnlyTheFirst) {
  const std::string dir = make_scenario("cam_check_all", 4);
  const std::string f2 = dir + "/frames/000002.pgm";
  std::FILE* f = std::fopen(f2.c_str(), "wb");
  CHECK(f != nullptr);
  std::fputs("P5\n16 8\n1\n", f);  // maxval 1: refused by the one reader
  for (int i = 0; i < kW * kH; ++i) std::fputc(1, f);
  std::fclose(f);
  hal::sim::LockStepClock clock;
  hal::sim::ScenarioCamera cam(clock);
  io::ErrorText err;
  CHECK_FALSE(cam.open(config_for(dir), err));
  STRCMP_CONTAINS("000002.pgm: header field maxval is 1", err.c_str());
}
