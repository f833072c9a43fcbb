#pragma once
// Camera calibration files: read at init (may allocate, inside libyaml),
// never on the flight path.
//
// Two formats are read, the ones the usual tools write:
//  - OpenCV FileStorage YAML (`%YAML:1.0` header; calibrateCamera samples,
//    camera_calibration_parsers): keys image_width, image_height and the
//    `!!opencv-matrix` maps camera_matrix and distortion_coefficients
//    {rows, cols, dt, data};
//  - ROS camera_info YAML (camera_calibration, camera_info_manager): keys
//    image_width, image_height, camera_matrix {rows, cols, data},
//    distortion_model (plumb_bob), distortion_coefficients {rows, cols, data}.
// A file that cannot be opened or parsed, a missing key, a malformed or
// non-finite number, a wrong matrix size, a singular or skewed K, or a
// distortion model other than (k1, k2, p1, p2, k3) is refused with a
// message naming the file and the key. Extra keys (rectification and
// projection matrices, calibration time, ...) are ignored, but no key may
// appear twice in any mapping.
//
// Before libyaml builds the document the input is bounded (kMaxFileBytes,
// kMaxDepth, one document), because libyaml's scanner costs time quadratic
// in the flow nesting depth. A path that is a directory, a FIFO or a device
// is refused without blocking.
//
// What was read must then pass check_intrinsics(): the physical sanity
// checks (docs/calibration.md, "What is refused as implausible").
#include <cstddef>
#include <cstdint>

#include "aarvis/io/error_text.hpp"
#include "aarvis/pose/camera_model.hpp"

namespace aarvis::calibration {

enum class CalibrationStatus : std::uint8_t {
  Ok,
  OpenFailed,   // the file cannot be opened
  ParseError,   // not YAML, or not a mapping at the top
  MissingKey,   // a required key is absent
  BadValue,     // malformed, non-finite, out of range or wrongly sized
  Unsupported,  // a distortion model or skew this camera model lacks
  Singular,     // K is singular (fx, fy or K[2][2] zero)
  WriteFailed,
  DuplicateKey,  // a key appears twice in one mapping
  TooLarge,      // over kMaxFileBytes, kMaxDepth levels or kMaxKeys keys in a mapping
  Implausible,   // fails check_intrinsics (principal point, field of view, distortion)
};
const char* to_string(CalibrationStatus s) noexcept;

// Input bounds. A calibration file is ~1 KB; 1 MiB leaves room for files
// that also carry per-view image points. OpenCV and ROS files nest 3 levels.
constexpr std::size_t kMaxFileBytes = std::size_t{1} << 20;
constexpr int kMaxDepth = 32;
constexpr int kMaxKeys = 256;  // keys in one mapping (bounds the duplicate search)

// Plausibility limits of check_intrinsics (why: docs/calibration.md).
constexpr double kMinFovDeg = 5.0;  // per axis, pinhole (fx, fy, cx, cy and the size)
constexpr double kMaxFovDeg = 150.0;
constexpr double kMinAspect = 0.5;  // fy / fx
constexpr double kMaxAspect = 2.0;
constexpr double kMinRadialScale = 0.5;  // r_d / r from the centre to the farthest corner
constexpr double kMaxRadialScale = 1.5;
constexpr double kMaxRoundTripPx = 0.01;  // pixel -> undistort -> project, over the image
constexpr double kMaxIdealRadius = 11.43;  // tan(85 deg): where the search for a ray stops
constexpr int kRoundTripGrid = 33;  // kRoundTripGrid^2 pixels, corners and edges included

// What check_intrinsics measured (for aarvis-calib's report). Radii are
// normalised (divided by f); r ideal (pinhole), r_d distorted.
struct IntrinsicsSanity {
  double hfov_deg = 0, vfov_deg = 0;  // pinhole, through the image edges
  double aspect = 0;                  // fy / fx
  double corner_rd = 0;               // r_d of the image corner farthest from (cx, cy)
  double corner_r = 0;                // its ideal r (0 if the distortion folds before it)
  double fold_r = 0;                  // first r > 0 with dr_d/dr = 0 (0: none below kMaxIdealRadius)
  double min_scale = 1, max_scale = 1;  // extremes of r_d / r on [0, corner_r]
  double roundtrip_max_px = 0;          // over the kRoundTripGrid^2 pixels
};

// The physical sanity checks, in this order: the principal point inside the
// image; each axis's pinhole field of view in [kMinFovDeg, kMaxFovDeg] and
// fy/fx in [kMinAspect, kMaxAspect]; the radial distortion monotonic
// (dr_d/dr > 0) from the centre out past the farthest corner, with r_d / r
// in [kMinRadialScale, kMaxRadialScale] there; and the camera model's own
// undistortion round-tripping every grid pixel within kMaxRoundTripPx with
// a positive distortion Jacobian (tangential terms included). Returns Ok or
// Implausible (BadValue if `k` is not even intrinsics_valid), with a message
// "NAME: FIELD: ..." naming `name` and the field (camera_matrix or
// distortion_coefficients). The loader calls it on everything it reads;
// aarvis-calib reads through the loader and calls it again for `sanity`.
CalibrationStatus check_intrinsics(const pose::CameraIntrinsics& k, const char* name,
                                   io::ErrorText& error,
                                   IntrinsicsSanity* sanity = nullptr) noexcept;

enum class CalibrationFormat : std::uint8_t { Unknown, OpenCv, RosCameraInfo };

// Reads `path` into `out` (untouched on failure).
CalibrationStatus load_calibration(const char* path, pose::CameraIntrinsics& out,
                                   io::ErrorText& error,
                                   CalibrationFormat* format = nullptr) noexcept;

// Same from text in memory; `name` stands for the file in messages.
CalibrationStatus load_calibration_text(const char* text, std::size_t length, const char* name,
                                        pose::CameraIntrinsics& out, io::ErrorText& error,
                                        CalibrationFormat* format = nullptr) noexcept;

// Writes `k` in OpenCV FileStorage format (readable by cv::FileStorage and
// by load_calibration): aarvis-calib convert and the e2e test write with it.
// Refuses what check_intrinsics refuses: it writes only what the loader
// reads back.
CalibrationStatus write_opencv_calibration(const char* path, const pose::CameraIntrinsics& k,
                                           io::ErrorText& error) noexcept;

}  // namespace aarvis::calibration
