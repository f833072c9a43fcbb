// SystemdHealth against a notify socket the test binds itself (what systemd
// does for a Type=notify / WatchdogSec unit): pathname and abstract
// addresses, the no-socket case, and a socket that does not exist.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "aarvis/hal/linux/systemd_health.hpp"
#include "alloc_guard.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::hal::lnx::NotifyStatus;
using aarvis::hal::lnx::parse_watchdog_usec;
using aarvis::hal::lnx::SystemdHealth;

namespace {

// A unix datagram socket bound at `name` ("/path" or "@abstract"), as
// systemd's notify socket is.
class NotifyReceiver {
 public:
  explicit NotifyReceiver(const char* name) {
    std::snprintf(name_, sizeof name_, "%s", name);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::size_t len = std::strlen(name);
    std::memcpy(a.sun_path, name, len);
    socklen_t alen = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len + 1);
    if (name[0] == '@') {
      a.sun_path[0] = '\0';
      alen = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len);
    } else {
      ::unlink(name);
    }
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), alen) == 0;
  }
  ~NotifyReceiver() {
    if (fd_ >= 0) ::close(fd_);
    if (name_[0] == '/') ::unlink(name_);
  }
  NotifyReceiver(const NotifyReceiver&) = delete;
  NotifyReceiver& operator=(const NotifyReceiver&) = delete;

  bool bound() const { return bound_; }
  // The next datagram as a string; "" when none is queued.
  const char* next() {
    const ssize_t n = ::recv(fd_, buf_, sizeof buf_ - 1, MSG_DONTWAIT);
    buf_[n > 0 ? n : 0] = '\0';
    return buf_;
  }

 private:
  char name_[108] = {};
  char buf_[256] = {};
  int fd_ = -1;
  bool bound_ = false;
};

// Unique per process: CTest may run this binary while another build does.
void temp_name(char (&out)[108], const char* prefix, const char* tag) {
  std::snprintf(out, sizeof out, "%saarvis-notify-%ld-%s", prefix, static_cast<long>(::getpid()),
                tag);
}

}  // namespace

TEST_GROUP(SystemdHealth){void teardown() override{::unsetenv("NOTIFY_SOCKET");
::unsetenv("WATCHDOG_USEC");
::unsetenv("WATCHDOG_PID");
}
}
;

TEST(SystemdHealth, KicksReachAPathnameNotifySocketFromTheEnvironment) {
  char path[108];
  temp_name(path, "/tmp/", "path");
  NotifyReceiver rx(path);
  CHECK_TRUE(rx.bound());
  ::setenv("NOTIFY_SOCKET", path, 1);
  ::setenv("WATCHDOG_USEC", "50000", 1);
  SystemdHealth h;
  CHECK(h.init() == NotifyStatus::Ok);
  CHECK_TRUE(h.enabled());
  LONGLONGS_EQUAL(50'000'000, h.watchdog_period_ns());
  STRCMP_EQUAL("", rx.next());  // init sends nothing

  {
    aarvis::test::AllocGuard g;
    for (int i = 0; i < 3; ++i) h.kick_watchdog();
    LONGS_EQUAL(0, g.allocations());
  }
  for (int i = 0; i < 3; ++i) STRCMP_EQUAL("WATCHDOG=1", rx.next());
  STRCMP_EQUAL("", rx.next());
  const auto c = h.counters();
  LONGS_EQUAL(3, c.kicks);
  LONGS_EQUAL(3, c.kicks_sent);
  LONGS_EQUAL(0, c.send_failures);
}

TEST(SystemdHealth, KicksReachAnAbstractNotifySocket) {
  char name[108];
  temp_name(name, "@", "abstract");
  NotifyReceiver rx(name);
  CHECK_TRUE(rx.bound());
  SystemdHealth h;
  CHECK(h.init(name, nullptr) == NotifyStatus::Ok);
  LONGLONGS_EQUAL(0, h.watchdog_period_ns());  // no WATCHDOG_USEC: no period
  h.kick_watchdog();
  STRCMP_EQUAL("WATCHDOG=1", rx.next());
  CHECK_TRUE(h.notify_ready());
  STRCMP_EQUAL("READY=1", rx.next());
  LONGS_EQUAL(1, h.counters().kicks_sent);
}

TEST(SystemdHealth, SetHealthyKeepsTheValueAndSendsNoStatusOfItsOwn) {
  // The board's once-a-second line is the only STATUS= writer: a
  // "STATUS=healthy" from here would overwrite the track state.
  char name[108];
  temp_name(name, "@", "healthy");
  NotifyReceiver rx(name);
  CHECK_TRUE(rx.bound());
  SystemdHealth h;
  CHECK(h.init(name, nullptr) == NotifyStatus::Ok);
  h.set_healthy(true);
  h.set_healthy(true);
  h.set_healthy(false);
  CHECK_FALSE(h.healthy());
  h.set_healthy(true);
  CHECK_TRUE(h.healthy());
  STRCMP_EQUAL("", rx.next());
  const auto c = h.counters();
  LONGS_EQUAL(0, c.status_sent);
  LONGS_EQUAL(2, c.healthy_changes);  // the first value is not a change
  LONGS_EQUAL(0, c.kicks);
}

TEST(SystemdHealth, NotifyStatusSendsTheTextBoundedWithoutAllocating) {
  char name[108];
  temp_name(name, "@", "status");
  NotifyReceiver rx(name);
  CHECK_TRUE(rx.bound());
  SystemdHealth h;
  CHECK(h.init(name, nullptr) == NotifyStatus::Ok);
  char longest[SystemdHealth::kMaxStatusText + 40];
  std::memset(longest, 'x', sizeof longest - 1);
  longest[sizeof longest - 1] = '\0';
  {
    aarvis::test::AllocGuard g;
    CHECK_TRUE(h.notify_status("tracking pos=(+0.100 -0.200 +5.000) m"));
    CHECK_TRUE(h.notify_status(longest));
    LONGS_EQUAL(0, g.allocations());
  }
  STRCMP_EQUAL("STATUS=tracking pos=(+0.100 -0.200 +5.000) m", rx.next());
  const char* cut = rx.next();
  LONGS_EQUAL(sizeof("STATUS=") - 1 + SystemdHealth::kMaxStatusText, std::strlen(cut));
  STRNCMP_EQUAL("STATUS=xxxx", cut, 11);
  STRCMP_EQUAL("", rx.next());
  const auto c = h.counters();
  LONGS_EQUAL(2, c.status_sent);
  LONGS_EQUAL(1, c.status_truncated);
  CHECK_FALSE(h.notify_status(nullptr));
}

TEST(SystemdHealth, WithoutNotifySocketEverythingIsANoOpThatSaysSo) {
  ::unsetenv("NOTIFY_SOCKET");
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  SystemdHealth h;
  CHECK(h.init() == NotifyStatus::NoSocket);
  CHECK_FALSE(h.enabled());
  h.kick_watchdog();
  h.kick_watchdog();
  h.set_healthy(false);
  CHECK_FALSE(h.notify_ready());
  CHECK_FALSE(h.notify_status("detecting"));
  const auto c = h.counters();
  LONGS_EQUAL(2, c.kicks);
  LONGS_EQUAL(0, c.kicks_sent);
  LONGS_EQUAL(0, c.send_failures);
  LONGS_EQUAL(0, c.status_sent);
  CHECK(h.init("", nullptr) == NotifyStatus::NoSocket);
}

TEST(SystemdHealth, AMissingSocketCountsSendFailuresAndKeepsTrying) {
  char path[108];
  temp_name(path, "/tmp/", "missing");
  ::unlink(path);
  SystemdHealth h;
  CHECK(h.init(path, "100000") == NotifyStatus::Ok);  // resolved, not connected
  CHECK_TRUE(h.enabled());
  for (int i = 0; i < 5; ++i) h.kick_watchdog();
  CHECK_FALSE(h.notify_status("detecting"));
  auto c = h.counters();
  LONGS_EQUAL(5, c.kicks);
  LONGS_EQUAL(0, c.kicks_sent);
  LONGS_EQUAL(6, c.send_failures);
  LONGS_EQUAL(ENOENT, c.last_errno);

  // The socket appears (systemd re-created it): the next kick gets through.
  NotifyReceiver rx(path);
  CHECK_TRUE(rx.bound());
  h.kick_watchdog();
  STRCMP_EQUAL("WATCHDOG=1", rx.next());
  c = h.counters();
  LONGS_EQUAL(1, c.kicks_sent);
  LONGS_EQUAL(6, c.send_failures);
}

TEST(SystemdHealth, AnAbstractNameNobodyBoundFailsCleanly) {
  char name[108];
  temp_name(name, "@", "nobody");
  SystemdHealth h;
  CHECK(h.init(name, nullptr) == NotifyStatus::Ok);
  h.kick_watchdog();
  LONGS_EQUAL(1, h.counters().send_failures);
  LONGS_EQUAL(ECONNREFUSED, h.counters().last_errno);
}

TEST(SystemdHealth, UnusableAddressesAreRefusedAtInit) {
  SystemdHealth h;
  CHECK(h.init("relative/path", nullptr) == NotifyStatus::BadAddress);
  CHECK(h.init("vsock:2:1234", nullptr) == NotifyStatus::BadAddress);
  CHECK(h.init("@", nullptr) == NotifyStatus::BadAddress);
  char longest[200];
  std::memset(longest, 'a', sizeof longest);
  longest[0] = '/';
  longest[108] = '\0';  // 108 characters: no room for the terminator
  CHECK(h.init(longest, nullptr) == NotifyStatus::BadAddress);
  longest[107] = '\0';  // 107 + NUL fits
  CHECK(h.init(longest, nullptr) == NotifyStatus::Ok);
  longest[0] = '@';
  longest[107] = 'a';
  longest[108] = 'a';
  longest[109] = '\0';  // '@' + 108 name bytes: one more than sun_path
  CHECK(h.init(longest, nullptr) == NotifyStatus::BadAddress);
  CHECK_FALSE(h.enabled());
  h.kick_watchdog();  // disabled after the failed init: no send attempted
  LONGS_EQUAL(0, h.counters().send_failures);
}

TEST(SystemdHealth, WatchdogUsecParsing) {
  LONGLONGS_EQUAL(20'000'000'000LL, parse_watchdog_usec("20000000"));
  LONGLONGS_EQUAL(1'000, parse_watchdog_usec("1"));
  LONGLONGS_EQUAL(0, parse_watchdog_usec(nullptr));
  LONGLONGS_EQUAL(0, parse_watchdog_usec(""));
  LONGLONGS_EQUAL(0, parse_watchdog_usec("0"));
  LONGLONGS_EQUAL(0, parse_watchdog_usec("-5"));
  LONGLONGS_EQUAL(0, parse_watchdog_usec("12ms"));
  LONGLONGS_EQUAL(0, parse_watchdog_usec(" 12"));
  LONGLONGS_EQUAL(0, parse_watchdog_usec("99999999999999999999"));  // > int64
  LONGLONGS_EQUAL(0, parse_watchdog_usec("9223372036854775807"));   // * 1000 overflows
}

TEST(SystemdHealth, AWatchdogForAnotherPidIsNotOurs) {
  char mine[32];
  std::snprintf(mine, sizeof mine, "%ld", static_cast<long>(::getpid()));
  SystemdHealth h;
  (void)h.init(nullptr, "40000", mine);
  LONGLONGS_EQUAL(40'000'000, h.watchdog_period_ns());
  (void)h.init(nullptr, "40000", "1");
  LONGLONGS_EQUAL(0, h.watchdog_period_ns());
  (void)h.init(nullptr, "40000", "x");
  LONGLONGS_EQUAL(0, h.watchdog_period_ns());
}
