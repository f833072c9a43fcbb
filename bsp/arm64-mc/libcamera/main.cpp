// aarvis-fw-libcamera: aarvis-fw with the libcamera camera backend
// (board.camera_backend = "libcamera" on arm64-mc; docs/target.md). main()
// owns the process's one LibcameraCamera and constructs the board with a
// factory that opens it (started once at init to check the format and size).
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <memory>

#include "aarvis/app/firmware.hpp"
#include "aarvis/hal/linux/libcamera_camera.hpp"
#include "aarvis/hal/strings.hpp"
#include "aarvis/bsp/arm64_mc_board.hpp"

namespace {

using aarvis::config::CameraFormat;
namespace lnx = aarvis::hal::lnx;

lnx::LibcameraFormat format_of(CameraFormat f) noexcept {
  switch (f) {
    case CameraFormat::Grey:
      return lnx::LibcameraFormat::R8;
    case CameraFormat::Yuyv:
      return lnx::LibcameraFormat::Yuyv;
    case CameraFormat::Rgb888:
      return lnx::LibcameraFormat::Rgb888;
    case CameraFormat::Bgr888:
      return lnx::LibcameraFormat::Bgr888;
  }
  return lnx::LibcameraFormat::R8;
}

aarvis::hal::Camera* make_libcamera(void* storage, const aarvis::config::Config& c,
                                    aarvis::io::ErrorText& error) noexcept {
  lnx::LibcameraConfig lc;
  // camera.device: part of a libcamera camera id ("Sensor B"); a /dev path or
  // "" means the first camera.
  if (std::strncmp(c.camera.device, "/dev/", 5) != 0) {
    const int n = std::snprintf(lc.camera_id, sizeof lc.camera_id, "%s", c.camera.device);
    if (n < 0 || static_cast<std::size_t>(n) >= sizeof lc.camera_id) {
      error.set("%s: 'camera.device' = \"%s\" is longer than %zu characters (libcamera id)", c.file,
                c.camera.device, sizeof lc.camera_id - 1);
      return nullptr;
    }
  }
  lc.format = format_of(c.board_hw.camera_format);
  lc.width = c.camera.width;  // exactly (no size adjustment, as with V4L2)
  lc.height = c.camera.height;
  lc.fps = static_cast<int>(std::lround(c.camera.frame_rate_hz));
  lc.buffer_count = c.board_hw.camera_buffers;
  aarvis::hal::CameraStatus st = aarvis::hal::CameraStatus::Ok;
  lnx::LibcameraExtra x;
  aarvis::hal::Camera* cam =
      lnx::open_libcamera(*static_cast<lnx::LibcameraCamera*>(storage), lc, st, x);
  if (cam == nullptr) {
    const char* hint = "";
    if (x.failed_step == lnx::LibcameraStep::NoCamera) {
      hint = " (camera.device: a libcamera camera id, cam --list)";
    } else if (st == aarvis::hal::CameraStatus::WrongFormat) {
      hint =
          " (camera.width/height, board.camera_format: cam --list-properties; vimc: RGB888 or "
          "BGR888, width a multiple of 6)";
    }
    error.set("camera libcamera '%s' %s %dx%d: %s at step %s: %s%s",
              lc.camera_id[0] != '\0' ? lc.camera_id : "(first)", lnx::to_string(lc.format),
              lc.width, lc.height, aarvis::hal::to_string(st), lnx::to_string(x.failed_step),
              std::strerror(x.failed_errno), hint);
    return nullptr;
  }
  return cam;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--version") == 0 || std::strcmp(argv[i], "--help") == 0) {
      std::printf("aarvis-fw-libcamera: camera backends v4l2 and libcamera\n");
      break;
    }
  }
  // Init-time storage for the whole process: the camera, then the board.
  const auto camera =
      std::make_unique<lnx::LibcameraCamera>(lnx::LibcameraConfig{});  // flight-ok: init
  const auto board = std::make_unique<aarvis::bsp::Arm64McBoard>(&make_libcamera,
                                                                 camera.get());  // flight-ok: init
  return aarvis::app::run(argc, argv, *board);
}
