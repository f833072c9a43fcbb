#pragma once
// The synthetic camera: renders the drogue, the probe and the background
// into an 8-bit grey frame and measures the frame's ground truth.
//
// Rendering is by inverse mapping: every output pixel is undistorted to a
// normalised ray (camera model of aarvis/pose), the ray is intersected with
// the drogue's plane, and the drogue pattern is evaluated at the hit point.
// Perspective under inclination and lens distortion are therefore exact.
// The rays are computed once; per frame only the drogue's bounding box is
// ray-traced (outer edges anti-aliased over the pixel footprint). Order:
// background -> drogue -> motion blur (drogue region) -> probe (fixed in
// the camera, precomputed) -> exposure and vignetting -> sensor noise.
#include <cstdint>
#include <vector>

#include "aarvis/imaging/image.hpp"
#include "aarvis/pose/camera_model.hpp"
#include "aarvis/pose/extrinsic.hpp"
#include "aarvis/sim/background.hpp"
#include "aarvis/sim/camera_effects.hpp"
#include "aarvis/sim/drogue_geometry.hpp"
#include "aarvis/sim/probe_geometry.hpp"
#include "aarvis/sim/relative_pose.hpp"
#include "aarvis/sim/truth.hpp"

namespace aarvis::sim {

struct RenderSetup {
  pose::CameraIntrinsics camera;
  DrogueGeometry drogue;
  ProbeGeometry probe;
  BackgroundKind background = BackgroundKind::Tanker;
  SkyTone sky = SkyTone::Normal;  // the background's tone (brighter or darker than the canopy)
  CameraEffects effects;
  pose::CameraToProbe camera_to_probe = pose::CameraToProbe::paper_default();
  std::uint64_t seed = 1;  // background layout and sensor noise
};

// The simulated camera of the paper (sec. 2): 640x480, fx = fy = 1080 px,
// principal point at the centre, small barrel distortion (k1 = -0.05).
pose::CameraIntrinsics default_camera(int width = 640, int height = 480);

// The drogue's projection, without rendering (analytic part of the truth).
struct DrogueProjection {
  bool in_front = false;  // whole rim in front of the camera
  double u_px = 0.0, v_px = 0.0;
  double diameter_px = 0.0;
  double bbox_x0 = 0.0, bbox_y0 = 0.0, bbox_x1 = 0.0, bbox_y1 = 0.0;
  double frac_inside = 0.0;         // rim polygon area inside the image / total
  double centre_frac_inside = 0.0;  // same for the dark coupling centre
};
DrogueProjection project_drogue(const pose::CameraModel& cam, const DrogueGeometry& g,
                                const RelativePose& pose);

class SceneRenderer {
 public:
  explicit SceneRenderer(const RenderSetup& setup);

  int width() const noexcept { return setup_.camera.width; }
  int height() const noexcept { return setup_.camera.height; }
  const RenderSetup& setup() const noexcept { return setup_; }
  const pose::CameraModel& camera() const noexcept { return camera_; }
  // Nonzero where the probe covers the image.
  imaging::ConstImageU8 probe_mask() const noexcept {
    return imaging::ConstImageU8(probe_mask_.data(), width(), height());
  }

  // Renders `now` (with motion blur from `previous`, if given) into out
  // (width x height, any stride) and fills the truth row (frame and time
  // included). frame_index seeds the sensor noise, so any frame can be
  // rendered alone and comes out identical.
  void render(const RelativePose& now, const RelativePose* previous, int frame_index,
              imaging::ImageU8 out, TruthRow& truth);
  // The same with a given exposure gain instead of the profile's.
  void render(const RelativePose& now, const RelativePose* previous, int frame_index,
              imaging::ImageU8 out, TruthRow& truth, double exposure_gain);

 private:
  struct Counts {
    long inside = 0;
    long occluded = 0;
    long centre = 0;
    long centre_occluded = 0;
  };
  void draw_drogue(const RelativePose& pose, imaging::ImageU8 out, const imaging::Rect& box,
                   Counts& counts) const;
  void blur_region(imaging::ImageU8 out, const imaging::Rect& box, double bx, double by);
  void finish(imaging::ImageU8 out, double gain, int frame_index) const;

  RenderSetup setup_;
  pose::CameraModel camera_;
  Background background_;
  std::vector<float> rays_;  // (xn, yn) per pixel, row-major
  std::vector<std::uint8_t> probe_mask_;
  std::vector<std::uint8_t> probe_grey_;
  std::vector<float> vignette_;
  std::vector<float> noise_;  // unit normal variates
  std::vector<std::uint8_t> scratch_;
};

}  // namespace aarvis::sim
