// Host tests of LibcameraCamera against the real libcamera 0.0.3 on a
// machine without cameras: clean, named failures, no crash, the loop calls
// report NotStarted, stop() is idempotent and a retry works.
#include <cstring>

#include "CppUTest/TestHarness.h"
// (after TestHarness.h, which it needs)
#include "CppUTest/MemoryLeakWarningPlugin.h"
#include "aarvis/hal/linux/libcamera_camera.hpp"
#include "alloc_guard.hpp"

using namespace aarvis::hal;
using namespace aarvis::hal::lnx;

// libcamera keeps process-wide state made on first use (log categories, the
// IPA manager's lists): not a per-test leak, so CppUTest's new/delete
// accounting is off in this group. ASan's leak check stays on, with
// libcamera_lsan.supp for the loader's own dlopen bookkeeping.
TEST_GROUP(LibcameraCamera){
    void setup() override{MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
}
void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
}
;

TEST(LibcameraCamera, BadConfigIsRefusedBeforeLibcamera) {
  LibcameraConfig c;
  c.buffer_count = 1;
  LibcameraCamera cam(c);
  CHECK(cam.start() == CameraStatus::Error);
  CHECK(cam.extra().failed_step == LibcameraStep::Configure);
  CHECK_FALSE(cam.streaming());
  c.buffer_count = kMaxLibcameraRequests + 1;
  LibcameraCamera cam2(c);
  CHECK(cam2.start() == CameraStatus::Error);
}

TEST(LibcameraCamera, MissingCameraIsDeviceLostAndTheLoopCallsStaySafe) {
  LibcameraConfig c;
  std::strncpy(c.camera_id, "no-such-camera-aarvis", sizeof c.camera_id - 1);
  LibcameraCamera cam(c);
  for (int attempt = 0; attempt < 2; ++attempt) {  // a retry starts a new manager
    CHECK(cam.start() == CameraStatus::DeviceLost);
    CHECK(cam.extra().failed_step == LibcameraStep::NoCamera);
    STRCMP_EQUAL("no camera", to_string(cam.extra().failed_step));
  }
  Frame f;
  aarvis::test::AllocGuard g;
  CHECK(cam.acquire_latest(f, 1'000'000) == CameraStatus::NotStarted);
  cam.release(f);
  LONGS_EQUAL(0, g.allocations());
  cam.stop();
  cam.stop();
  const CameraCounters k = cam.counters();
  UNSIGNED_LONGS_EQUAL(0, k.frames);
  UNSIGNED_LONGS_EQUAL(0, k.timeouts);
}

TEST(LibcameraCamera, FactoryOpensTheCallersCameraAndNamesTheFailure) {
  LibcameraConfig c;
  std::strncpy(c.camera_id, "no-such-camera-aarvis", sizeof c.camera_id - 1);
  CameraStatus st = CameraStatus::Ok;
  LibcameraExtra x;
  LibcameraCamera cam{LibcameraConfig{}};
  CHECK(open_libcamera(cam, c, st, x) == nullptr);
  CHECK(st == CameraStatus::DeviceLost);
  CHECK(x.failed_step == LibcameraStep::NoCamera);
  // The configuration went to the caller's camera: its own start() fails the same way.
  CHECK_FALSE(cam.streaming());
  CHECK(cam.start() == CameraStatus::DeviceLost);
  CHECK(cam.extra().failed_step == LibcameraStep::NoCamera);
}

TEST(LibcameraCamera, FormatNames) {
  STRCMP_EQUAL("BGR888", to_string(LibcameraFormat::Bgr888));
  STRCMP_EQUAL("R8", to_string(LibcameraFormat::R8));
  STRCMP_EQUAL("requeue thread", to_string(LibcameraStep::Thread));
}
