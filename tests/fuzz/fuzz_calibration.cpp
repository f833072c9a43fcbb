// libFuzzer target: calibration::load_calibration_text (OpenCV / ROS YAML).
// Invariants: no crash / UB; Ok implies valid intrinsics (finite, fx, fy > 0);
// a refusal says why.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "aarvis/calibration/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  aarvis::pose::CameraIntrinsics k;
  aarvis::io::ErrorText error;
  const auto s = aarvis::calibration::load_calibration_text(reinterpret_cast<const char*>(data),
                                                            size, "fuzz.yaml", k, error);
  if (s == aarvis::calibration::CalibrationStatus::Ok) {
    if (!aarvis::pose::intrinsics_valid(k)) std::abort();
  } else if (error.empty()) {
    std::abort();
  }
  return 0;
}
