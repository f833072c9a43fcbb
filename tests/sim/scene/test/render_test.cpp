// Synthetic camera: the rendered drogue agrees with the camera model's
// projection, and the truth flags are right in constructed cases.
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scene_renderer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;

namespace {

struct Frame {
  std::vector<std::uint8_t> px;
  int w = 0;
  int h = 0;
  aarvis::imaging::ImageU8 view() { return aarvis::imaging::ImageU8(px.data(), w, h); }
  int at(int x, int y) const { return px[static_cast<std::size_t>(y * w + x)]; }
};

RenderSetup ideal_setup(BackgroundKind bg = BackgroundKind::Flat) {
  RenderSetup s;
  s.camera = default_camera();
  s.background = bg;
  s.effects.enabled = false;
  return s;
}

// One renderer for all tests (building one computes a ray per pixel):
// created before main, so CppUTest's leak checker does not see it.
SceneRenderer g_ideal(ideal_setup());

Frame render(SceneRenderer& r, const RelativePose& p, TruthRow& truth) {
  Frame f;
  f.w = r.width();
  f.h = r.height();
  f.px.resize(static_cast<std::size_t>(f.w * f.h));
  r.render(p, nullptr, 0, f.view(), truth);
  return f;
}

// Centroid of the dark coupling: pixels darker than the midpoint of the
// coupling and the collar, within the collar around a starting guess.
Eigen::Vector2d dark_centroid(const Frame& f, const DrogueGeometry& g, double u0, double v0,
                              double radius_px) {
  const double level = 0.5 * (g.coupling_grey + g.collar_grey);
  double sx = 0.0;
  double sy = 0.0;
  double n = 0.0;
  const int r = static_cast<int>(radius_px);
  for (int y = static_cast<int>(v0) - r; y <= static_cast<int>(v0) + r; ++y) {
    for (int x = static_cast<int>(u0) - r; x <= static_cast<int>(u0) + r; ++x) {
      if (std::hypot(x - u0, y - v0) > radius_px) continue;
      if (f.at(x, y) < level) {
        sx += x;
        sy += y;
        n += 1.0;
      }
    }
  }
  return Eigen::Vector2d(sx / n, sy / n);
}

// Outer edges of the bright rim along a row (or column) through (u, v):
// the sub-pixel positions where the profile crosses the midpoint of the rim
// and the flat background, searching inward from the ends.
// Only the window [centre - span, centre + span] is searched (the probe is
// bright too).
double edge_span(const Frame& f, const DrogueGeometry& g, int fixed, bool horizontal, double centre,
                 double span) {
  const double level = 0.5 * (g.rim_grey + 100.0);
  const int n = horizontal ? f.w : f.h;
  const int first = std::max(1, static_cast<int>(centre - span));
  const int last = std::min(n - 2, static_cast<int>(centre + span));
  const auto val = [&](int i) { return horizontal ? f.at(i, fixed) : f.at(fixed, i); };
  double lo = -1.0;
  double hi = -1.0;
  for (int i = first; i <= last; ++i) {
    if (val(i - 1) < level && val(i) >= level) {
      lo = i - 1 + (level - val(i - 1)) / (val(i) - val(i - 1));
      break;
    }
  }
  for (int i = last; i >= first; --i) {
    if (val(i + 1) < level && val(i) >= level) {
      hi = i + (val(i) - level) / (val(i) - val(i + 1));
      break;
    }
  }
  return hi - lo;
}

void check_geometry(const RelativePose& p) {
  SceneRenderer& r = g_ideal;
  TruthRow t;
  const Frame f = render(r, p, t);
  const DrogueGeometry& g = r.setup().drogue;
  const aarvis::pose::CameraModel& cam = r.camera();
  // Centre: projection of the coupling centre vs the dark region's centroid.
  const double collar_px =
      t.diameter_px * (g.centre_radius() + 0.5 * g.collar_width_m) / g.outer_diameter_m;
  const Eigen::Vector2d c = dark_centroid(f, g, t.u_px, t.v_px, collar_px);
  const Eigen::Vector2d expect = cam.project(p.drogue_cam);
  DOUBLES_EQUAL(expect.x(), c.x(), 0.5);
  DOUBLES_EQUAL(expect.y(), c.y(), 0.5);
  DOUBLES_EQUAL(expect.x(), t.u_px, 1e-9);
  // Diameter across the centre, horizontally and vertically, vs the
  // projections of the rim points along the drogue's axes.
  const double R = g.outer_radius();
  const Eigen::Vector3d e1 = p.R_cam_drogue.col(0);
  const Eigen::Vector3d e2 = p.R_cam_drogue.col(1);
  const double w_proj =
      (cam.project(p.drogue_cam + R * e1) - cam.project(p.drogue_cam - R * e1)).norm();
  const double h_proj =
      (cam.project(p.drogue_cam + R * e2) - cam.project(p.drogue_cam - R * e2)).norm();
  const int row = static_cast<int>(std::lround(expect.y()));
  const int col = static_cast<int>(std::lround(expect.x()));
  const double span = 0.75 * t.diameter_px;
  DOUBLES_EQUAL(w_proj, edge_span(f, g, row, true, expect.x(), span), 0.5);
  DOUBLES_EQUAL(h_proj, edge_span(f, g, col, false, expect.y(), span), 0.5);
  // The truth's equivalent diameter lies between the axes' diameters.
  CHECK(t.diameter_px > std::min(w_proj, h_proj) - 0.5);
  CHECK(t.diameter_px < std::max(w_proj, h_proj) + 0.5);
}

}  // namespace

TEST_GROUP(Render){};

TEST(Render, FaceOnDrogueMatchesTheProjection) {
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.31, -0.22, 4.0);
  check_geometry(p);
}

TEST(Render, InclinedDrogueOffAxisMatchesTheProjection) {
  // 15 deg pitch, off-axis (distortion matters here), at 3 m.
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(-0.45, -0.30, 3.0);
  p.R_cam_drogue =
      Eigen::AngleAxisd(15.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  check_geometry(p);
}

TEST(Render, FarDrogueMatchesTheProjection) {
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.2, -0.5, 7.5);
  check_geometry(p);
}

TEST(Render, DrogueOutOfViewFlags) {
  SceneRenderer& r = g_ideal;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(3.0, 0.0, 4.0);  // ~800 px right of the image
  TruthRow t;
  const Frame f = render(r, p, t);
  DOUBLES_EQUAL(0.0, t.frac_inside, 0.0);
  CHECK_FALSE(t.centre_visible);
  // Nothing but background and probe in the image.
  const auto mask = r.probe_mask();
  bool only_bg = true;
  for (int y = 0; y < f.h; ++y) {
    for (int x = 0; x < f.w; ++x) {
      if (mask.at(x, y) == 0 && f.at(x, y) != 100) only_bg = false;
    }
  }
  CHECK(only_bg);
}

TEST(Render, DrogueHalfOutOfViewFlags) {
  SceneRenderer& r = g_ideal;
  const auto& k = r.setup().camera;
  // Centre on the left image border (u = -0.5), above the probe.
  RelativePose p;
  const double z = 4.0;
  p.drogue_cam = Eigen::Vector3d((-0.5 - k.cx) / k.fx * z, -0.3, z);
  // Solve for the distorted border exactly.
  for (int it = 0; it < 20; ++it) {
    const double u = r.camera().project(p.drogue_cam).x();
    p.drogue_cam.x() -= (u + 0.5) / k.fx * z;
  }
  TruthRow t;
  (void)render(r, p, t);
  DOUBLES_EQUAL(0.5, t.frac_inside, 0.02);
  CHECK_FALSE(t.centre_visible);
  DOUBLES_EQUAL(0.0, t.frac_occluded, 0.0);
}

TEST(Render, DrogueBehindTheProbeFlags) {
  SceneRenderer& r = g_ideal;
  const ProbeGeometry& pg = r.setup().probe;
  // On the line of sight through the centre of the probe tip, 8 m away: the
  // nozzle (0.12 m at 1.6 m) covers the whole 0.61 m drogue at 8 m.
  const double z = 8.0;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(pg.axis_x_m / pg.tip_z_m * z, pg.axis_y_m / pg.tip_z_m * z, z);
  TruthRow t;
  (void)render(r, p, t);
  DOUBLES_EQUAL(1.0, t.frac_inside, 1e-9);
  CHECK(t.frac_occluded > 0.6);
  CHECK_FALSE(t.centre_visible);
}

TEST(Render, DrogueInClearViewFlags) {
  SceneRenderer& r = g_ideal;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.3, -0.4, 5.0);
  TruthRow t;
  (void)render(r, p, t);
  DOUBLES_EQUAL(1.0, t.frac_inside, 1e-9);
  DOUBLES_EQUAL(0.0, t.frac_occluded, 0.0);
  CHECK(t.centre_visible);
  // Probe frame: X forward = camera z.
  DOUBLES_EQUAL(5.0, t.drogue_probe.x(), 1e-9);
  DOUBLES_EQUAL(0.3, t.drogue_probe.y(), 1e-9);
  DOUBLES_EQUAL(-0.4, t.drogue_probe.z(), 1e-9);
}

TEST(Render, PartialProbeOcclusionIsMeasured) {
  // The drogue centre just above the probe tip at 3 m: the probe covers part
  // of the lower canopy but not the dark centre.
  SceneRenderer& r = g_ideal;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.10, 0.02, 3.0);
  TruthRow t;
  (void)render(r, p, t);
  // Independent estimate: the share of the drogue's (face-on: circular)
  // disc in the image that the probe mask covers.
  const auto mask = r.probe_mask();
  long inside = 0;
  long covered = 0;
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      const double rr = std::hypot(x - t.u_px, y - t.v_px);
      if (rr < 0.5 * t.diameter_px) {
        ++inside;
        if (mask.at(x, y) != 0) ++covered;
      }
    }
  }
  const double expect = static_cast<double>(covered) / static_cast<double>(inside);
  CHECK(expect > 0.02);
  DOUBLES_EQUAL(expect, t.frac_occluded, 0.02);
  CHECK(t.centre_visible);
}

TEST(Render, ProbeMaskCoversTheLowerImage) {
  SceneRenderer& r = g_ideal;
  const auto mask = r.probe_mask();
  long n = 0;
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) n += mask.at(x, y) != 0 ? 1 : 0;
  }
  CHECK(n > 10000);
  CHECK(n < mask.width() * mask.height() / 3);
  CHECK(mask.at(320, 10) == 0);  // top: sky
  CHECK(mask.at(static_cast<int>(320 + 1080 * 0.05 / 1.3), 470) != 0 ||
        mask.at(400, 470) != 0);  // bottom: probe tube
}

TEST(Render, CameraEffectsChangeTheImageDeterministically) {
  RenderSetup s = ideal_setup(BackgroundKind::Sky);
  s.camera = default_camera(160, 120);  // small: two renderers are built here
  s.effects.enabled = true;
  s.seed = 3;
  SceneRenderer r1(s);
  SceneRenderer r2(s);
  RelativePose p0;
  p0.drogue_cam = Eigen::Vector3d(0.0, -0.2, 4.0);
  RelativePose p1 = p0;
  p1.t_s = 1.0 / 30.0;
  p1.drogue_cam.x() += 0.1;  // 27 px in one frame: motion blur
  TruthRow t;
  Frame a;
  a.w = r1.width();
  a.h = r1.height();
  a.px.resize(static_cast<std::size_t>(a.w * a.h));
  Frame b = a;
  Frame c = a;
  r1.render(p1, &p0, 5, a.view(), t);
  r2.render(p1, &p0, 5, b.view(), t);
  r2.render(p1, &p0, 6, c.view(), t);  // other frame: other noise
  CHECK(a.px == b.px);
  CHECK(a.px != c.px);
}

namespace {
// Frame 5 of x-400 at 160x120 with the given noise and exposure scales.
std::vector<std::uint8_t> scaled_frame(double noise, double exposure) {
  Options o;
  o.width = 160;
  o.height = 120;
  o.noise_scale = noise;
  o.exposure_scale = exposure;
  auto sc = Scenario::make("x-400", o);
  std::vector<std::uint8_t> px(160u * 120u);
  TruthRow t;
  sc->render(5, aarvis::imaging::ImageU8(px.data(), 160, 120), t);
  return px;
}
double mean_grey(const std::vector<std::uint8_t>& px) {
  return std::accumulate(px.begin(), px.end(), 0.0) / static_cast<double>(px.size());
}
double mean_abs_diff(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::fabs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
  return s / static_cast<double>(a.size());
}
}  // namespace

TEST(Render, NoiseAndExposureScalesOfTheRobustnessSweep) {
  const std::vector<std::uint8_t> base = scaled_frame(1.0, 1.0);
  CHECK(base == scaled_frame(1.0, 1.0));
  // No noise at all vs three times the noise: the noisier frame is further away.
  const std::vector<std::uint8_t> quiet = scaled_frame(0.0, 1.0);
  const std::vector<std::uint8_t> loud = scaled_frame(3.0, 1.0);
  CHECK(mean_abs_diff(quiet, loud) > 2.0 * mean_abs_diff(quiet, base));
  // Exposure 1.3: brighter on average (clipping keeps it below 1.3x).
  const double m1 = mean_grey(base);
  const double m13 = mean_grey(scaled_frame(1.0, 1.3));
  CHECK(m13 > 1.1 * m1);
  CHECK(m13 < 1.31 * m1);
  Options bad;
  bad.noise_scale = -1.0;
  CHECK_THROWS(std::invalid_argument, Scenario::make("x-400", bad));
  bad.noise_scale = 1.0;
  bad.exposure_scale = 0.0;
  CHECK_THROWS(std::invalid_argument, Scenario::make("x-400", bad));
}
