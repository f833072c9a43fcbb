// Unit tests of hal/linux that need no kernel support: the pure logic, and
// clean failures when the device or the protocol is missing (the build
// machines have no AF_CAN and no /dev/video*).
#include <linux/can.h>
#include <linux/can/error.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "CppUTest/TestHarness.h"
#include "aarvis/hal/linux/camera_logic.hpp"
#include "aarvis/hal/linux/can_logic.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "aarvis/hal/linux/realtime.hpp"
#include "aarvis/hal/linux/socketcan_bus.hpp"
#include "aarvis/hal/linux/v4l2_camera.hpp"
#include "alloc_guard.hpp"

using namespace aarvis::hal;
using namespace aarvis::hal::lnx;

TEST_GROUP(CanErrorFrames){};

TEST(CanErrorFrames, BusOffWinsOverEverything) {
  const std::uint8_t d[8] = {0, CAN_ERR_CRTL_ACTIVE, 0, 0, 0, 0, 0, 0};
  CHECK(apply_error_frame(CanControllerState::ErrorActive,
                          CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CRTL,
                          d) == CanControllerState::BusOff);
}

TEST(CanErrorFrames, PassiveFromControllerBits) {
  const std::uint8_t tx[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0};
  const std::uint8_t rx[8] = {0, CAN_ERR_CRTL_RX_PASSIVE, 0, 0, 0, 0, 0, 0};
  CHECK(apply_error_frame(CanControllerState::ErrorActive, CAN_ERR_FLAG | CAN_ERR_CRTL, tx) ==
        CanControllerState::ErrorPassive);
  CHECK(apply_error_frame(CanControllerState::ErrorActive, CAN_ERR_FLAG | CAN_ERR_CRTL, rx) ==
        CanControllerState::ErrorPassive);
}

TEST(CanErrorFrames, WarningsAndProtocolErrorsKeepTheState) {
  const std::uint8_t warn[8] = {0, CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_WARNING, 0, 0, 0, 0, 0,
                                0};
  CHECK(apply_error_frame(CanControllerState::ErrorActive, CAN_ERR_FLAG | CAN_ERR_CRTL, warn) ==
        CanControllerState::ErrorActive);
  const std::uint8_t none[8] = {};
  CHECK(apply_error_frame(CanControllerState::ErrorPassive,
                          CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_LOSTARB,
                          none) == CanControllerState::ErrorPassive);
}

TEST(CanErrorFrames, RestartAndActiveRecover) {
  const std::uint8_t none[8] = {};
  CHECK(apply_error_frame(CanControllerState::BusOff, CAN_ERR_FLAG | CAN_ERR_RESTARTED, none) ==
        CanControllerState::ErrorActive);
  const std::uint8_t active[8] = {0, CAN_ERR_CRTL_ACTIVE, 0, 0, 0, 0, 0, 0};
  CHECK(apply_error_frame(CanControllerState::ErrorPassive, CAN_ERR_FLAG | CAN_ERR_CRTL, active) ==
        CanControllerState::ErrorActive);
}

TEST(CanErrorFrames, ErrorCountersRaiseToPassive) {
  const std::uint8_t high[8] = {0, 0, 0, 0, 0, 0, 130, 5};
  const std::uint8_t low[8] = {0, 0, 0, 0, 0, 0, 90, 5};
  CHECK(apply_error_frame(CanControllerState::ErrorActive, CAN_ERR_FLAG | CAN_ERR_CNT, high) ==
        CanControllerState::ErrorPassive);
  CHECK(apply_error_frame(CanControllerState::ErrorActive, CAN_ERR_FLAG | CAN_ERR_CNT, low) ==
        CanControllerState::ErrorActive);
}

TEST(CanErrorFrames, SendErrnoClassification) {
  CHECK(classify_send_errno(ENOBUFS) == CanTxResult::QueueFull);
  CHECK(classify_send_errno(EAGAIN) == CanTxResult::QueueFull);
  CHECK(classify_send_errno(ENETDOWN) == CanTxResult::Error);
  CHECK(classify_send_errno(EBADF) == CanTxResult::Error);
  CHECK(is_link_down_errno(ENETDOWN));
  CHECK(is_link_down_errno(ENODEV));
  CHECK_FALSE(is_link_down_errno(ENOBUFS));
}

TEST_GROUP(Timestamps){};

TEST(Timestamps, RealtimeStampMapsOntoMonotonic) {
  // Wall clock 1.7e18 ns, monotonic 5 s: a frame stamped 3 ms ago (realtime)
  // is 3 ms before monotonic now.
  const std::int64_t rt_now = 1'700'000'000'000'000'000;
  const std::int64_t mono_now = 5'000'000'000;
  LONGLONGS_EQUAL(mono_now - 3'000'000,
                  realtime_to_monotonic(rt_now - 3'000'000, rt_now, mono_now));
}

TEST(Timestamps, FutureStampIsClampedToNow) {
  const std::int64_t rt_now = 2'000'000'000'000;
  const std::int64_t mono_now = 7'000'000;
  LONGLONGS_EQUAL(mono_now, realtime_to_monotonic(rt_now + 50'000'000, rt_now, mono_now));
}

TEST(Timestamps, PosixClockIsMonotonicAndSleepsUntilTheDeadline) {
  PosixClock clock;
  const std::int64_t t0 = clock.now_ns();
  const std::int64_t deadline = t0 + 2'000'000;  // 2 ms
  clock.sleep_until(deadline);
  const std::int64_t t1 = clock.now_ns();
  CHECK(t1 >= deadline);
  clock.sleep_until(t0);  // in the past: returns at once
  CHECK(clock.now_ns() >= t1);
}

TEST_GROUP(LumaView){};

TEST(LumaView, YuyvExposesYWithPixelStepTwo) {
  constexpr int w = 6;
  constexpr int h = 3;
  constexpr int stride = w * 2 + 4;  // padded line
  std::uint8_t buf[stride * h];
  std::memset(buf, 0xEE, sizeof(buf));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      buf[y * stride + 2 * x] = static_cast<std::uint8_t>(10 * y + x);  // Y
      buf[y * stride + 2 * x + 1] = 128;                                // U or V
    }
  }
  aarvis::test::AllocGuard g;
  const Frame f = make_luma_frame(buf, PixelFormat::Yuyv, w, h, stride);
  LONGS_EQUAL(2, f.pixel_step);
  LONGS_EQUAL(stride, f.stride_bytes);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      LONGS_EQUAL(10 * y + x, luma_at(f, x, y));
    }
  }
  LONGS_EQUAL(0, g.allocations());
}

TEST(LumaView, GreyIsPixelStepOne) {
  std::uint8_t buf[8 * 2] = {};
  buf[8 + 3] = 77;
  const Frame f = make_luma_frame(buf, PixelFormat::Grey8, 5, 2, 8);
  LONGS_EQUAL(1, f.pixel_step);
  LONGS_EQUAL(77, luma_at(f, 3, 1));
  LONGS_EQUAL(16, min_image_bytes(PixelFormat::Grey8, 2, 8));
  LONGS_EQUAL(0, min_image_bytes(PixelFormat::Grey8, 0, 8));
}

TEST_GROUP(Sequence){};

TEST(Sequence, GapsAreCountedAsDrops) {
  SequenceTracker t;
  LONGS_EQUAL(0, t.update(10));  // first frame: no predecessor
  LONGS_EQUAL(0, t.update(11));
  LONGS_EQUAL(2, t.update(14));
  LONGS_EQUAL(0, t.update(15));
  LONGS_EQUAL(2, t.total_dropped());
}

TEST(Sequence, WrapAndRestart) {
  SequenceTracker t;
  t.update(0xFFFFFFFEU);
  LONGS_EQUAL(1, t.update(0x00000000U));       // 0xFFFFFFFF was lost
  LONGS_EQUAL(0, t.update(0x00000000U));       // repeated: no gap
  LONGS_EQUAL(0, t.update(0x00000000U - 5U));  // backwards: resync, no gap
  t.reset();
  LONGS_EQUAL(0, t.update(100));
  LONGS_EQUAL(1, t.total_dropped());
}

TEST_GROUP(MissingDevices){};

TEST(MissingDevices, CameraOnAbsentNodeReportsDeviceLost) {
  V4l2Config cfg;
  std::strcpy(cfg.device, "/dev/video99");
  cfg.reopen_period_ns = 0;  // retry on every call
  V4l2Camera cam(cfg);
  Frame f;
  CHECK(cam.acquire_latest(f, 1'000'000) == CameraStatus::NotStarted);
  CHECK(cam.start() == CameraStatus::DeviceLost);
  CHECK(cam.extra().failed_step == V4l2Step::Open);
  LONGS_EQUAL(ENOENT, cam.counters().last_errno);
  aarvis::test::AllocGuard g;
  for (int i = 0; i < 3; ++i) {
    CHECK(cam.acquire_latest(f, 1'000'000) == CameraStatus::DeviceLost);
  }
  LONGS_EQUAL(0, g.allocations());
  LONGS_EQUAL(3, cam.counters().reopen_attempts);
  LONGS_EQUAL(0, cam.counters().frames);
  cam.release(f);  // no frame: harmless
  cam.stop();
}

TEST(MissingDevices, CameraOnNonVideoFileIsAnError) {
  V4l2Config cfg;
  std::strcpy(cfg.device, "/dev/null");
  V4l2Camera cam(cfg);
  CHECK(cam.start() == CameraStatus::Error);
  CHECK(cam.extra().failed_step == V4l2Step::QueryCap);
}

TEST(MissingDevices, CanOnMissingInterfaceFailsCleanly) {
  SocketCanConfig cfg;
  std::strcpy(cfg.interface, "nonexistent0");
  cfg.reopen_interval_calls = 2;
  SocketCanBus bus(cfg);
  const CanOpenStatus s = bus.open();
  // No AF_CAN on the build machine, no such interface where there is one.
  CHECK(s == CanOpenStatus::NoSocketCan || s == CanOpenStatus::NoInterface);
  CHECK_FALSE(bus.is_open());
  aarvis::test::AllocGuard g;
  CanFrame f;
  f.id = 0x123;
  f.dlc = 1;
  for (int i = 0; i < 4; ++i) {
    CHECK(bus.send(f) == CanTxResult::Error);
    CHECK_FALSE(bus.receive(f));
  }
  LONGS_EQUAL(0, g.allocations());
  LONGS_EQUAL(4, bus.status().tx_dropped);
  LONGS_EQUAL(0, bus.status().tx_frames);
  CHECK(bus.counters().reopen_attempts >= 2);
}

TEST(MissingDevices, CanRejectsBadConfig) {
  SocketCanConfig cfg;
  cfg.interface[0] = '\0';
  SocketCanBus bus(cfg);
  CHECK(bus.open() == CanOpenStatus::BadConfig);
  SocketCanConfig many;
  many.rx_id_count = kMaxCanRxFilters + 1;
  SocketCanBus bus2(many);
  CHECK(bus2.open() == CanOpenStatus::BadConfig);
}

TEST_GROUP(Realtime){};

TEST(Realtime, NothingRequestedIsAllApplied) {
  const RealtimeReport r = apply_realtime(RealtimeConfig{}, false);
  CHECK(r.scheduler == RtStep::NotRequested);
  CHECK(r.all_applied());
}

TEST(Realtime, EachStepReportsAndNeverAborts) {
  RealtimeConfig c;
  c.cpu = 0;
  c.prefault_stack_bytes = 64 * 1024;
  c.fifo_priority = 200;  // out of range: Failed, degraded, not fatal
  const RealtimeReport r = apply_realtime(c, false);
  CHECK(r.affinity == RtStep::Applied);
  CHECK(r.stack_prefault == RtStep::Applied);
  CHECK(r.scheduler == RtStep::Failed);
  LONGS_EQUAL(EINVAL, r.scheduler_errno);
  CHECK_FALSE(r.all_applied());
  RealtimeConfig bad_cpu;
  bad_cpu.cpu = 100000;
  CHECK(apply_realtime(bad_cpu, false).affinity == RtStep::Failed);
}
