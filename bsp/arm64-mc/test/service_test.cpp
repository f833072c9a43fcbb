// The supervised service's side of arm64-mc against a notify socket the test
// binds itself (what systemd does for the Type=notify, WatchdogSec unit):
// the real executive kicks the real SystemdHealth, so these are the
// datagrams systemd would get. READY=1 and the once-a-second STATUS= line
// (bsp::ServiceStatus, as Arm64McBoard::after_cycle sends it), and a stalled
// cycle: no WATCHDOG=1 while it hangs, one when it completes.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "aarvis/bsp/service_status.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/hal/linux/systemd_health.hpp"
#include "alloc_guard.hpp"
#include "fakes.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::bsp::ServiceStatus;
using aarvis::executive::CycleInput;
using aarvis::executive::CycleRecord;
using aarvis::executive::CycleWork;
using aarvis::executive::Executive;
using aarvis::executive::ExecutiveConfig;
using aarvis::executive::Measurement;
using aarvis::executive::VisionState;
using aarvis::executive::test::FakeCamera;
using aarvis::executive::test::FakeClock;
using aarvis::executive::test::RecordingLink;
using aarvis::hal::CanControllerState;
using aarvis::hal::lnx::NotifyStatus;
using aarvis::hal::lnx::SystemdHealth;

namespace {

constexpr std::int64_t kP = 16'666'667;

// systemd's end: an abstract unix datagram socket, unique per process.
class NotifySocket {
 public:
  NotifySocket() {
    std::snprintf(name_, sizeof name_, "@aarvis-service-test-%ld", static_cast<long>(::getpid()));
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::size_t len = std::strlen(name_);
    std::memcpy(a.sun_path + 1, name_ + 1, len - 1);
    const auto alen = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len);
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), alen) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  const char* name() const { return name_; }
  bool bound() const { return bound_; }
  // The next queued datagram, "" when none.
  const char* next() {
    const ssize_t n = ::recv(fd_, buf_, sizeof buf_ - 1, MSG_DONTWAIT);
    buf_[n > 0 ? n : 0] = '\0';
    return buf_;
  }
  // Drains the queue: how many WATCHDOG=1, and the last STATUS= seen.
  int drain_kicks(char* last_status, std::size_t cap) {
    int kicks = 0;
    for (int i = 0; i < 100000; ++i) {
      const char* d = next();
      if (d[0] == '\0') break;
      if (std::strcmp(d, "WATCHDOG=1") == 0) {
        ++kicks;
      } else if (last_status != nullptr && std::strncmp(d, "STATUS=", 7) == 0) {
        std::snprintf(last_status, cap, "%s", d);
      }
    }
    return kicks;
  }

 private:
  char name_[64] = {};
  char buf_[512] = {};
  int fd_ = -1;
  bool bound_ = false;
};

// A constant measurement; the cycle numbered `stall_cycle` hangs for
// `stall_periods` periods of virtual time, one period at a time, and looks
// at the notify socket after each: what systemd sees while the loop hangs.
class StallingWork final : public CycleWork {
 public:
  StallingWork(FakeClock& clock, NotifySocket& socket) noexcept : clock_(clock), socket_(socket) {}
  void detect_or_track(const CycleInput& in) noexcept override {
    ++calls_;
    fresh_ = in.frame != nullptr;
    if (in.frame != nullptr) exposure_ = in.frame->exposure_ns;
    clock_.advance(3'000'000);
    if (calls_ != stall_cycle_) return;
    for (int i = 0; i < stall_periods_; ++i) {
      clock_.advance(kP);
      kicks_during_stall_ += socket_.drain_kicks(nullptr, 0);
      ++periods_stalled_;
    }
  }
  void estimate_pose(Measurement& out) noexcept override {
    out = Measurement{};
    out.state = VisionState::Tracking;
    if (!fresh_) return;
    out.valid = true;
    out.position_m = Eigen::Vector3d(0.1, -0.2, 5.0);
    out.sigma_m = Eigen::Vector3d(0.01, 0.01, 0.05);
    out.exposure_ns = exposure_;
  }
  void reset() noexcept override {}

  FakeClock& clock_;
  NotifySocket& socket_;
  int calls_ = 0;
  bool fresh_ = false;
  std::int64_t exposure_ = 0;
  int stall_cycle_ = -1;
  int stall_periods_ = 0;
  int periods_stalled_ = 0;
  int kicks_during_stall_ = 0;
};

struct Rig {
  NotifySocket socket;
  FakeClock clock;
  FakeCamera camera{clock};
  StallingWork work{clock, socket};
  RecordingLink link;
  ExecutiveConfig config;
  SystemdHealth health;
  std::optional<Executive> exec;
  Rig() {
    config.frame_width = 8;
    config.frame_height = 8;
  }
  Executive& start() {
    exec.emplace(config, clock, camera, work, link, &health);
    exec->start();
    return *exec;
  }
};

}  // namespace

TEST_GROUP(ArmService){void teardown() override{::unsetenv("NOTIFY_SOCKET");
::unsetenv("WATCHDOG_USEC");
}
}
;

TEST(ArmService, ReadyThenAStatusLineWithTheTrackStateOncePerSecond) {
  Rig rig;
  CHECK_TRUE(rig.socket.bound());
  ::setenv("NOTIFY_SOCKET", rig.socket.name(), 1);
  ::setenv("WATCHDOG_USEC", "1000000", 1);
  CHECK(rig.health.init() == NotifyStatus::Ok);  // from the environment, as the board does
  STRCMP_EQUAL("", rig.socket.next());            // init says nothing: READY=1 is the board's call
  CHECK_TRUE(rig.health.notify_ready());
  STRCMP_EQUAL("READY=1", rig.socket.next());

  Executive& e = rig.start();
  ServiceStatus status;
  char lines[3][512] = {};
  int line_count = 0;
  int kicks = 0;
  // 3.5 s at 60 Hz: three status lines, one per second, after the cycle's kick.
  for (int i = 0; i < 210; ++i) {
    const CycleRecord* r = nullptr;
    {
      aarvis::test::AllocGuard g;
      r = &e.step();
      const char* line = status.after_cycle(*r, CanControllerState::ErrorActive);
      if (line != nullptr) CHECK_TRUE(rig.health.notify_status(line));
      LONGS_EQUAL(0, g.allocations());
    }
    for (int d = 0; d < 4; ++d) {
      const char* got = rig.socket.next();
      if (got[0] == '\0') break;
      if (std::strcmp(got, "WATCHDOG=1") == 0) {
        ++kicks;
      } else {
        CHECK_TRUE(line_count < 3);
        std::snprintf(lines[line_count], sizeof lines[0], "%s", got);
        ++line_count;
      }
    }
  }
  LONGS_EQUAL(210, kicks);  // one WATCHDOG=1 per completed cycle
  LONGS_EQUAL(3, line_count);
  LONGS_EQUAL(3, status.lines());
  // The first window holds the opening cycle too: 61 cycles, then 60 a second.
  STRCMP_EQUAL(
      "STATUS=tracking pos=(+0.100 -0.200 +5.000) m fps=61/61 overruns=0 camera-faults=0 "
      "can=error-active",
      lines[0]);
  STRCMP_EQUAL(
      "STATUS=tracking pos=(+0.100 -0.200 +5.000) m fps=60/60 overruns=0 camera-faults=0 "
      "can=error-active",
      lines[2]);
  LONGS_EQUAL(3, rig.health.counters().status_sent);
}

TEST(ArmService, TheStatusLineSaysCameraFaultsAndNoPositionWhileDetecting) {
  Rig rig;
  Executive& e = rig.start();
  ServiceStatus status;
  rig.camera.fail_next_ = 1000;  // every acquire times out
  const char* line = nullptr;
  for (int i = 0; i < 61 && line == nullptr; ++i) {
    line = status.after_cycle(e.step(), CanControllerState::BusOff);
  }
  CHECK(line != nullptr);
  STRCMP_EQUAL("detecting pos=none fps=0/61 overruns=0 camera-faults=61 can=bus-off", line);
}

TEST(ArmService, AStalledLoopSendsNoWatchdogUntilTheCycleCompletes) {
  Rig rig;
  CHECK_TRUE(rig.socket.bound());
  // WatchdogSec=3 periods (the unit's is 1 s = 60 periods: the same shape).
  CHECK(rig.health.init(rig.socket.name(), "50000") == NotifyStatus::Ok);
  rig.work.stall_cycle_ = 30;
  rig.work.stall_periods_ = 10;  // hangs for 10 periods, over three times the watchdog
  Executive& e = rig.start();
  std::int64_t last_kick_ns = 0;
  std::int64_t longest_gap_ns = 0;
  int kicks = 0;
  for (int i = 1; i <= 60; ++i) {
    const CycleRecord& r = e.step();
    const int got = rig.socket.drain_kicks(nullptr, 0);
    LONGS_EQUAL(1, got);  // exactly one datagram per completed cycle
    kicks += got;
    if (i > 1 && r.end_ns - last_kick_ns > longest_gap_ns) longest_gap_ns = r.end_ns - last_kick_ns;
    last_kick_ns = r.end_ns;
  }
  LONGS_EQUAL(60, kicks);
  LONGS_EQUAL(10, rig.work.periods_stalled_);
  LONGS_EQUAL(0, rig.work.kicks_during_stall_);  // nothing kicked while the cycle hung
  // systemd's view: the kick gap spans the stall, past the 3-period watchdog.
  CHECK_TRUE(longest_gap_ns >= 10 * kP);
  CHECK_TRUE(longest_gap_ns > rig.health.watchdog_period_ns());
  LONGS_EQUAL(60, rig.health.counters().kicks_sent);
}

// The flight recorder's dropped records (a disk too slow for the ring) are
// on the status line when it is on, and absent when it is off.
TEST(ArmService, TheStatusLineCountsTheRecordersDroppedRecordsWhenItIsOn) {
  ServiceStatus on;
  ServiceStatus off;
  CycleRecord r;
  r.deadline_ns = 0;
  CHECK_TRUE(on.after_cycle(r, CanControllerState::ErrorActive, 7) == nullptr);
  CHECK_TRUE(off.after_cycle(r, CanControllerState::ErrorActive) == nullptr);
  r.deadline_ns = ServiceStatus::kPeriodNs;
  STRCMP_CONTAINS(" rec-dropped=7", on.after_cycle(r, CanControllerState::ErrorActive, 7));
  CHECK_TRUE(std::strstr(off.after_cycle(r, CanControllerState::ErrorActive), "rec-dropped") ==
             nullptr);
}

// The recorder's state (record-start / record-stop COMMANDs) is on the line:
// rec=recording, rec=stopped, rec=disabled (the board passes "disabled" when
// [recorder] enabled = false).
TEST(ArmService, TheStatusLineShowsTheRecordersState) {
  ServiceStatus s;
  CycleRecord r;
  r.deadline_ns = 0;
  CHECK_TRUE(s.after_cycle(r, CanControllerState::ErrorActive, 0, "recording") == nullptr);
  r.deadline_ns = ServiceStatus::kPeriodNs;
  STRCMP_CONTAINS(" rec=recording rec-dropped=0",
                  s.after_cycle(r, CanControllerState::ErrorActive, 0, "recording"));
  r.deadline_ns = 2 * ServiceStatus::kPeriodNs;
  STRCMP_CONTAINS(" rec=stopped", s.after_cycle(r, CanControllerState::ErrorActive, 0, "stopped"));
  r.deadline_ns = 3 * ServiceStatus::kPeriodNs;
  const char* line = s.after_cycle(r, CanControllerState::ErrorActive, -1, "disabled");
  STRCMP_CONTAINS(" rec=disabled", line);
  CHECK_TRUE(std::strstr(line, "rec-dropped") == nullptr);
}
