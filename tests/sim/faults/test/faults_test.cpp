// Fault script parser and the fault decorators on small fakes (the firmware
// runs with them are the scenario tests in tests/faults/).
#include "aarvis/sim/faults.hpp"

#include <cstring>

#include "aarvis/icd/messages.hpp"
#include "aarvis/hal/sim/lockstep_clock.hpp"
#include "alloc_guard.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;

namespace {
// A 16x8 grey camera: frame k on the k-th acquire, pixel value 100.
class GreyCamera final : public hal::Camera {
 public:
  GreyCamera() {
    for (auto& p : px) p = 100;
  }
  hal::CameraStatus start() noexcept override { return hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t) noexcept override {
    out = hal::Frame{};
    out.luma = px;
    out.width = 16;
    out.height = 8;
    out.stride_bytes = 16;
    out.sequence = next++;
    out.buffer_index = static_cast<int>(out.sequence % 4);
    ++held;
    return hal::CameraStatus::Ok;
  }
  void release(const hal::Frame&) noexcept override { --held; }
  hal::CameraCounters counters() const noexcept override { return {}; }
  std::uint8_t px[128] = {};
  std::uint32_t next = 0;
  int held = 0;
};

class NullBus final : public hal::CanBus {
 public:
  hal::CanTxResult send(const hal::CanFrame&) noexcept override {
    ++sent;
    return hal::CanTxResult::Sent;
  }
  bool receive(hal::CanFrame&) noexcept override { return false; }
  hal::CanStatus status() const noexcept override { return {}; }
  int sent = 0;
};

sim::FaultScript parse_ok(const char* text) {
  sim::FaultScript s;
  io::ErrorText e;
  CHECK_TEXT(sim::parse_fault_script(text, "f.txt", s, e), e.c_str());
  return s;
}
void parse_fails(const char* text, const char* part1, const char* part2) {
  sim::FaultScript s;
  io::ErrorText e;
  CHECK_FALSE_TEXT(sim::parse_fault_script(text, "f.txt", s, e), text);
  STRCMP_CONTAINS(part1, e.c_str());
  STRCMP_CONTAINS(part2, e.c_str());
}
}  // namespace

TEST_GROUP(FaultScript){};

TEST(FaultScript, ParsesEveryKindCommentsAndBlankLines) {
  const sim::FaultScript s = parse_ok(
      "# header\n\ncamera_timeout 10 5\r\n  drop_frames 20 2 # c\nrepeat_frame 1 1\n"
      "wrong_size 1 1\nblack_frame 1 1\nsaturated_frame 1 1\nflash_frame 1 1\n"
      "can_tx_queue_full 1 3\ncan_error_passive 1 1\ncan_bus_off 1 1\nslow_stage 30 1 40.5\n"
      "command_bad_crc 1 2\ncommand_old_counter 1 2\ncommand_bad_mode 1 2");
  LONGS_EQUAL(sim::kFaultKindCount, s.count);
  for (int i = 0; i < s.count; ++i) LONGS_EQUAL(i, static_cast<int>(s.faults[i].kind));
  LONGS_EQUAL(10, s.faults[0].start_frame);
  LONGS_EQUAL(5, s.faults[0].count);
  LONGS_EQUAL(3, s.faults[0].line);
  DOUBLES_EQUAL(40.5, s.faults[10].stall_ms, 0.0);
}

TEST(FaultScript, ErrorsNameTheFileTheLineAndTheField) {
  parse_fails("\ncamera_timout 1 1\n", "f.txt:2: unknown fault 'camera_timout'", "camera_timeout");
  parse_fails("black_frame x 1\n", "f.txt:1:", "start frame 'x'");
  parse_fails("black_frame 1 0\n", "f.txt:1:", "count '0'");
  parse_fails("black_frame 1\n", "f.txt:1:", "needs a start frame and a count");
  parse_fails("black_frame 1 1 5\n", "f.txt:1:", "takes 3 fields");
  parse_fails("slow_stage 1 1\n", "f.txt:1:", "stall in ms");
  parse_fails("slow_stage 1 1 nan\n", "f.txt:1:", "stall in ms");
  parse_fails("command_bad_crc 1 33\n", "f.txt:1:", "at most 32");
  io::ErrorText e;
  sim::FaultScript s;
  CHECK_FALSE(sim::load_fault_script("/nonexistent/faults.txt", s, e));
  STRCMP_CONTAINS("/nonexistent/faults.txt", e.c_str());
}

TEST_GROUP(FaultyParts){};

TEST(FaultyParts, CameraFaultsAtTheirFramesAndNoAllocation) {
  hal::sim::LockStepClock clock;
  GreyCamera inner;
  sim::FaultState state(
      parse_ok("camera_timeout 2 2\nrepeat_frame 5 1\nwrong_size 6 1\n"
               "black_frame 7 1\nflash_frame 8 1\ndrop_frames 9 1\n"));
  sim::FaultyCamera cam(inner, clock, state, 16 * 8);
  hal::CameraStatus st[11];
  hal::Frame f[11];
  int pixel[11] = {};  // a pixel of each frame, read before the next acquire
  {
    aarvis::test::AllocGuard g;
    for (int k = 0; k < 11; ++k) {
      const std::int64_t t0 = clock.now_ns();
      st[k] = cam.acquire_latest(f[k], 2'000'000);
      if (st[k] == hal::CameraStatus::Ok) {
        pixel[k] = f[k].luma[17];
        cam.release(f[k]);
      } else {
        LONGS_EQUAL(2'000'000, clock.now_ns() - t0);  // the driver waited its timeout
      }
    }
    LONGS_EQUAL(0, g.allocations());
  }
  CHECK_TRUE(st[2] == hal::CameraStatus::Timeout && st[3] == hal::CameraStatus::Timeout);
  LONGS_EQUAL(1, f[1].sequence);
  LONGS_EQUAL(2, f[4].sequence);              // the stalled sensor's counter did not advance
  LONGS_EQUAL(f[4].sequence, f[5].sequence);  // repeated
  LONGS_EQUAL(8, f[6].width);
  LONGS_EQUAL(100, pixel[6]);
  LONGS_EQUAL(0, pixel[7]);
  LONGS_EQUAL(255, pixel[8]);  // 2 * 100 + 80, clamped
  CHECK_TRUE(st[9] == hal::CameraStatus::Timeout);
  LONGS_EQUAL(f[8].sequence + 2, f[10].sequence);  // the drop is a gap
  const sim::FaultTally& t = state.tally();
  LONGS_EQUAL(2, t.injected[static_cast<int>(sim::FaultKind::CameraTimeout)]);
  LONGS_EQUAL(1, t.injected[static_cast<int>(sim::FaultKind::DropFrames)]);
  LONGS_EQUAL(1, t.injected[static_cast<int>(sim::FaultKind::RepeatFrame)]);
  cam.stop();
  LONGS_EQUAL(0, inner.held);  // every buffer went back to the driver
}

TEST(FaultyParts, CanFaultsRefuseAndRecover) {
  hal::sim::LockStepClock clock;
  NullBus inner;
  sim::FaultState state(
      parse_ok("can_tx_queue_full 1 3\ncan_bus_off 4 2\n"
               "can_error_passive 7 1\ncommand_old_counter 8 2\n"));
  sim::FaultyCanBus bus(inner, clock, state, 0x300);
  hal::CanFrame f;
  int refused = 0;
  for (int k = 0; k < 9; ++k) {
    state.set_frame(k);
    for (int i = 0; i < 4; ++i) refused += bus.send(f) == hal::CanTxResult::Sent ? 0 : 1;
    if (k == 5) CHECK_TRUE(bus.status().state == hal::CanControllerState::BusOff);
    if (k == 6) CHECK_TRUE(bus.status().state == hal::CanControllerState::ErrorActive);
    if (k == 7) CHECK_TRUE(bus.status().state == hal::CanControllerState::ErrorPassive);
  }
  LONGS_EQUAL(3 + 8, refused);
  LONGS_EQUAL(refused, state.tally().can_refused);
  LONGS_EQUAL(1, state.tally().bus_off_events);
  LONGS_EQUAL(9 * 4 - refused, inner.sent);
  // The injected commands: one valid track, then two with an old counter.
  icd::CommandReceiver rx(icd::IdMap{0x300});
  icd::Command c{};
  int n = 0;
  while (bus.receive(f)) {
    const icd::CommandStatus s = rx.receive(f, c);
    CHECK_TRUE(s == (n == 0 ? icd::CommandStatus::Accepted : icd::CommandStatus::BadCounter));
    ++n;
  }
  LONGS_EQUAL(3, n);
}
