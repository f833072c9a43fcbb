#include "aarvis/sim/scene_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "aarvis/sim/random.hpp"

namespace aarvis::sim {
namespace {

constexpr int kRimPoints = 96;
constexpr std::size_t kNoiseTableSize = std::size_t{1} << 18U;
constexpr int kMaxBlurTaps = 12;
constexpr double kNearestZ = 0.05;  // m: a drogue closer than this is not drawn

// atan2 with |error| < 1e-5 rad (minimax polynomial on [0, 1]).
inline float fast_atan2(float y, float x) {
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  const float mn = std::min(ax, ay);
  const float mx = std::max(ax, ay);
  const float a = mn / (mx + 1e-30F);
  const float s = a * a;
  float r = ((-0.0464964749F * s + 0.15931422F) * s - 0.327622764F) * s * a + a;
  if (ay > ax) r = 1.57079637F - r;
  if (x < 0.0F) r = 3.14159274F - r;
  if (y < 0.0F) r = -r;
  return r;
}

// Coverage of a boundary at signed distance d (in units of the pixel
// footprint): 0 well inside, 1 well outside, linear across one pixel.
inline float ramp(float d_over_s) { return std::clamp(d_over_s + 0.5F, 0.0F, 1.0F); }

double polygon_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    a += p[j].x() * p[i].y() - p[i].x() * p[j].y();
  }
  return 0.5 * std::fabs(a);
}

// Sutherland-Hodgman clip of a polygon against one half-plane
// (coordinate `axis` compared with `limit`; keep >= if keep_greater).
std::vector<Eigen::Vector2d> clip_half(const std::vector<Eigen::Vector2d>& in, int axis,
                                       double limit, bool keep_greater) {
  std::vector<Eigen::Vector2d> out;
  if (in.empty()) return out;
  const auto inside = [&](const Eigen::Vector2d& p) {
    return keep_greater ? p(axis) >= limit : p(axis) <= limit;
  };
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d& a = in[i];
    const Eigen::Vector2d& b = in[(i + 1) % in.size()];
    const bool ia = inside(a);
    const bool ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double f = (limit - a(axis)) / (b(axis) - a(axis));
      out.push_back(a + f * (b - a));
    }
  }
  return out;
}

double area_inside(const std::vector<Eigen::Vector2d>& poly, int w, int h) {
  std::vector<Eigen::Vector2d> p = clip_half(poly, 0, -0.5, true);
  p = clip_half(p, 0, w - 0.5, false);
  p = clip_half(p, 1, -0.5, true);
  p = clip_half(p, 1, h - 0.5, false);
  return p.size() < 3 ? 0.0 : polygon_area(p);
}

bool project_circle(const pose::CameraModel& cam, const RelativePose& pose, double radius,
                    std::vector<Eigen::Vector2d>& poly) {
  const Eigen::Vector3d e1 = pose.R_cam_drogue.col(0);
  const Eigen::Vector3d e2 = pose.R_cam_drogue.col(1);
  poly.clear();
  for (int k = 0; k < kRimPoints; ++k) {
    const double a = 2.0 * M_PI * k / kRimPoints;
    const Eigen::Vector3d p = pose.drogue_cam + radius * (std::cos(a) * e1 + std::sin(a) * e2);
    if (p.z() <= kNearestZ) return false;
    poly.push_back(cam.project(p));
  }
  return true;
}

}  // namespace

pose::CameraIntrinsics default_camera(int width, int height) {
  pose::CameraIntrinsics k;
  k.fx = k.fy = 1080.0;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  k.k1 = -0.05;
  k.width = width;
  k.height = height;
  return k;
}

DrogueProjection project_drogue(const pose::CameraModel& cam, const DrogueGeometry& g,
                                const RelativePose& pose) {
  DrogueProjection d;
  std::vector<Eigen::Vector2d> rim;
  std::vector<Eigen::Vector2d> centre;
  if (!project_circle(cam, pose, g.outer_radius(), rim) ||
      !project_circle(cam, pose, g.centre_radius(), centre)) {
    return d;
  }
  d.in_front = true;
  const Eigen::Vector2d c = cam.project(pose.drogue_cam);
  d.u_px = c.x();
  d.v_px = c.y();
  d.bbox_x0 = d.bbox_x1 = rim[0].x();
  d.bbox_y0 = d.bbox_y1 = rim[0].y();
  for (const Eigen::Vector2d& p : rim) {
    d.bbox_x0 = std::min(d.bbox_x0, p.x());
    d.bbox_x1 = std::max(d.bbox_x1, p.x());
    d.bbox_y0 = std::min(d.bbox_y0, p.y());
    d.bbox_y1 = std::max(d.bbox_y1, p.y());
  }
  const int w = cam.intrinsics().width;
  const int h = cam.intrinsics().height;
  const double area = polygon_area(rim);
  // The polygon is inscribed in the ellipse: correct its area to the
  // ellipse's (ratio of a regular N-gon to its circle).
  const double inscribed = kRimPoints * std::sin(2.0 * M_PI / kRimPoints) / (2.0 * M_PI);
  d.diameter_px = 2.0 * std::sqrt(area / inscribed / M_PI);
  d.frac_inside = area > 0.0 ? std::min(1.0, area_inside(rim, w, h) / area) : 0.0;
  const double carea = polygon_area(centre);
  d.centre_frac_inside = carea > 0.0 ? std::min(1.0, area_inside(centre, w, h) / carea) : 0.0;
  return d;
}

SceneRenderer::SceneRenderer(const RenderSetup& setup)
    : setup_(setup),
      camera_(setup.camera),
      background_(setup.background, setup.camera.width, setup.camera.height,
                  derive_seed(setup.seed, 10), setup.sky) {
  if (!camera_.valid()) throw std::invalid_argument("SceneRenderer: invalid camera intrinsics");
  check_geometry(setup.drogue);
  const int w = width();
  const int h = height();
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  rays_.resize(2 * n);
  probe_mask_.assign(n, 0);
  probe_grey_.assign(n, 0);
  vignette_.resize(n);
  const ProbeGeometry& pg = setup.probe;
  const double corner2 = std::pow(0.5 * w, 2) + std::pow(0.5 * h, 2);
  const Eigen::Vector2d light = Eigen::Vector2d(-0.35, -0.94).normalized();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const Eigen::Vector2d xn = camera_.undistort_to_normalized(Eigen::Vector2d(x, y));
      rays_[2 * i] = static_cast<float>(xn.x());
      rays_[2 * i + 1] = static_cast<float>(xn.y());
      // Vignetting: quadratic fall-off to (1 - vignetting) at the corners.
      const double r2 = (std::pow(x - 0.5 * (w - 1), 2) + std::pow(y - 0.5 * (h - 1), 2)) / corner2;
      vignette_[i] = static_cast<float>(1.0 - setup.effects.vignetting * r2);
      // Probe: nearest hit of the ray (t xn, t yn, t) with the tube, the
      // nozzle and the tip face (all coaxial with the probe axis).
      const double a2 = xn.squaredNorm();
      const double bq = -2.0 * (xn.x() * pg.axis_x_m + xn.y() * pg.axis_y_m);
      const double c0 = pg.axis_x_m * pg.axis_x_m + pg.axis_y_m * pg.axis_y_m;
      double best_t = 1e30;
      double shade = 0.0;
      const auto cylinder = [&](double radius, double z0, double z1, double tone) {
        if (a2 < 1e-12) return;
        const double disc = bq * bq - 4.0 * a2 * (c0 - radius * radius);
        if (disc < 0.0) return;
        const double t = (-bq - std::sqrt(disc)) / (2.0 * a2);
        if (t < z0 || t > z1 || t >= best_t) return;
        const Eigen::Vector2d nrm =
            (Eigen::Vector2d(t * xn.x() - pg.axis_x_m, t * xn.y() - pg.axis_y_m) / radius);
        const double diffuse = std::max(0.0, nrm.dot(light));
        best_t = t;
        shade = tone * (38.0 + 150.0 * diffuse + 45.0 * std::pow(diffuse, 24.0));
      };
      cylinder(pg.tube_radius_m, pg.z_start_m, pg.tip_z_m - pg.nozzle_length_m, 1.0);
      cylinder(pg.nozzle_radius_m, pg.tip_z_m - pg.nozzle_length_m, pg.tip_z_m, 0.8);
      {
        // Tip face: the plane z = tip, inside the nozzle radius.
        const double t = pg.tip_z_m;
        const double dx = t * xn.x() - pg.axis_x_m;
        const double dy = t * xn.y() - pg.axis_y_m;
        const double rr = std::sqrt(dx * dx + dy * dy);
        if (t < best_t && rr <= pg.nozzle_radius_m) {
          best_t = t;
          shade = rr < 0.5 * pg.nozzle_radius_m ? 25.0 : 95.0;  // fuel valve, face
        }
      }
      if (best_t < 1e29) {
        probe_mask_[i] = 255;
        probe_grey_[i] = static_cast<std::uint8_t>(std::clamp(shade, 0.0, 255.0));
      }
    }
  }
  Rng rng(derive_seed(setup.seed, 11));
  noise_.resize(kNoiseTableSize);
  std::generate(noise_.begin(), noise_.end(), [&rng] { return static_cast<float>(rng.normal()); });
}

void SceneRenderer::render(const RelativePose& now, const RelativePose* previous, int frame_index,
                           imaging::ImageU8 out, TruthRow& truth) {
  const double gain = setup_.effects.enabled ? setup_.effects.exposure.gain(now.t_s) : 1.0;
  render(now, previous, frame_index, out, truth, gain);
}

void SceneRenderer::render(const RelativePose& now, const RelativePose* previous, int frame_index,
                           imaging::ImageU8 out, TruthRow& truth, double exposure_gain) {
  if (out.width() != width() || out.height() != height()) {
    throw std::invalid_argument("SceneRenderer::render: output is not the camera's size");
  }
  const double fx = setup_.camera.fx;
  background_.render(out, fx * std::tan(now.camera_yaw_rad), -fx * std::tan(now.camera_pitch_rad));

  const DrogueProjection proj = project_drogue(camera_, setup_.drogue, now);
  Counts counts;
  if (proj.in_front) {
    const imaging::Rect box{static_cast<int>(std::floor(proj.bbox_x0)) - 2,
                            static_cast<int>(std::floor(proj.bbox_y0)) - 2,
                            static_cast<int>(std::ceil(proj.bbox_x1 - proj.bbox_x0)) + 5,
                            static_cast<int>(std::ceil(proj.bbox_y1 - proj.bbox_y0)) + 5};
    const imaging::Rect clipped = imaging::intersect(box, out.bounds());
    if (!clipped.empty()) draw_drogue(now, out, clipped, counts);
    if (setup_.effects.enabled && previous != nullptr && now.t_s > previous->t_s &&
        previous->drogue_cam.z() > kNearestZ && !clipped.empty()) {
      const Eigen::Vector2d motion =
          camera_.project(now.drogue_cam) - camera_.project(previous->drogue_cam);
      const double scale = setup_.effects.shutter_s / (now.t_s - previous->t_s);
      blur_region(out, clipped, motion.x() * scale, motion.y() * scale);
    }
  }
  const double gain = setup_.effects.enabled ? exposure_gain : 1.0;
  finish(out, gain, frame_index);

  truth = TruthRow{};
  truth.frame = frame_index;
  truth.t_s = now.t_s;
  truth.drogue_cam = now.drogue_cam;
  truth.drogue_probe = setup_.camera_to_probe.to_probe(now.drogue_cam);
  const Eigen::Matrix3d& rpc = setup_.camera_to_probe.R_probe_cam;
  const Eigen::Matrix3d d = rpc * now.R_cam_drogue * rpc.transpose();
  constexpr double kRadToDeg = 180.0 / M_PI;
  truth.yaw_deg = std::atan2(d(1, 0), d(0, 0)) * kRadToDeg;
  truth.pitch_deg = std::asin(std::clamp(-d(2, 0), -1.0, 1.0)) * kRadToDeg;
  truth.roll_deg = std::atan2(d(2, 1), d(2, 2)) * kRadToDeg;
  truth.normal_cam = now.R_cam_drogue.col(2);
  truth.exposure_gain = gain;
  if (proj.in_front) {
    truth.u_px = proj.u_px;
    truth.v_px = proj.v_px;
    truth.diameter_px = proj.diameter_px;
    truth.bbox_x0 = proj.bbox_x0;
    truth.bbox_y0 = proj.bbox_y0;
    truth.bbox_x1 = proj.bbox_x1;
    truth.bbox_y1 = proj.bbox_y1;
    truth.frac_inside = proj.frac_inside;
    truth.frac_occluded = counts.inside > 0 ? static_cast<double>(counts.occluded) /
                                                  static_cast<double>(counts.inside)
                                            : 0.0;
    truth.centre_visible =
        proj.centre_frac_inside >= 0.95 && counts.centre > 0 &&
        static_cast<double>(counts.centre_occluded) <= 0.05 * static_cast<double>(counts.centre);
  }
}

void SceneRenderer::draw_drogue(const RelativePose& pose, imaging::ImageU8 out,
                                const imaging::Rect& box, Counts& counts) const {
  // The arithmetic of every layer `standard` has is kept exactly as it was
  // before the designs (its frames keep their bytes); the layers a design
  // may lack (band, seam, marks) are switched, not zeroed.
  const DrogueGeometry& g = setup_.drogue;
  const Eigen::Vector3f c = pose.drogue_cam.cast<float>();
  const Eigen::Vector3f e1 = pose.R_cam_drogue.col(0).cast<float>();
  const Eigen::Vector3f e2 = pose.R_cam_drogue.col(1).cast<float>();
  const Eigen::Vector3f n = pose.R_cam_drogue.col(2).cast<float>();
  const float nc = n.dot(c);
  if (nc <= 0.0F) return;  // the camera is behind the drogue's plane
  const float a0 = e1.dot(c);
  const float b0 = e2.dot(c);
  const auto fx = static_cast<float>(setup_.camera.fx);
  const auto r0 = static_cast<float>(g.throat_radius());
  const auto r1 = static_cast<float>(g.centre_radius());
  const auto r2 = static_cast<float>(g.collar_outer_radius());
  const auto r3 = static_cast<float>(g.band_inner_radius());
  const auto r4 = static_cast<float>(g.outer_radius());
  const bool band = g.has_band();
  const bool seam = g.seam_width_m > 0.0;
  const bool marks = g.rim_marks > 0;
  const auto seam_r = static_cast<float>(g.seam_radius_m);
  const auto seam_half = static_cast<float>(0.5 * g.seam_width_m);
  const auto strut_half = static_cast<float>(0.5 * g.strut_width_m);
  const auto sectors_per_rad = static_cast<float>(g.panels / (2.0 * M_PI));
  const auto rad_per_sector = static_cast<float>(2.0 * M_PI / g.panels);
  const auto marks_per_rad = static_cast<float>(g.rim_marks / (2.0 * M_PI));
  const auto rad_per_mark = marks ? static_cast<float>(2.0 * M_PI / g.rim_marks) : 0.0F;
  const auto mark_half = static_cast<float>(0.5 * g.rim_mark_width_m);
  const float r4_outer2 = (r4 + 0.05F) * (r4 + 0.05F);
  const int w = width();
  for (int y = box.y; y < box.bottom(); ++y) {
    std::uint8_t* row = out.row(y);
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = box.x; x < box.right(); ++x) {
      const std::size_t i = base + static_cast<std::size_t>(x);
      const float xn = rays_[2 * i];
      const float yn = rays_[2 * i + 1];
      const float denom = n.x() * xn + n.y() * yn + n.z();
      if (denom <= 1e-6F) continue;
      const float t = nc / denom;
      const float a = t * (e1.x() * xn + e1.y() * yn + e1.z()) - a0;
      const float b = t * (e2.x() * xn + e2.y() * yn + e2.z()) - b0;
      const float rr = a * a + b * b;
      if (rr > r4_outer2) continue;
      const float r = std::sqrt(rr);
      // Metres per pixel on the plane at the hit point.
      const float s = std::max(1e-6F, t * (xn * xn + yn * yn + 1.0F) / (fx * denom));
      const float inv_s = 1.0F / s;
      const float alpha = 1.0F - ramp((r - r4) * inv_s);
      if (alpha <= 0.0F) continue;
      const float ang = fast_atan2(b, a) + 3.14159274F;
      // The band's grey here: each mark is an arc centred in its 1/rim_marks
      // of the circle, anti-aliased along the circle like the struts.
      float rim = g.rim_grey;
      if (marks) {
        const float m = ang * marks_per_rad;
        const float mf = m - std::floor(m);
        const float mark_d = std::fabs(mf - 0.5F) * rad_per_mark * r - mark_half;
        rim = g.rim_mark_grey + (g.rim_grey - g.rim_mark_grey) * ramp(mark_d * inv_s);
      }
      float v = g.throat_grey;
      v += (g.coupling_grey - g.throat_grey) * ramp((r - r0) * inv_s);
      v += (g.collar_grey - g.coupling_grey) * ramp((r - r1) * inv_s);
      const float w_canopy = ramp((r - r2) * inv_s);
      const float w_rim = band ? ramp((r - r3) * inv_s) : 0.0F;
      if (w_canopy > 0.0F && w_rim < 1.0F) {
        // Canopy: panels between struts, shaded darker toward the centre
        // (the cone) and lit from above (drogue -y).
        const float sector = ang * sectors_per_rad;
        const float k = std::floor(sector);
        const float f = sector - k;
        const bool light = (static_cast<int>(k) & 1) == 0;
        float panel = light ? g.panel_light_grey : g.panel_dark_grey;
        panel *= (g.cone_inner + g.cone_gain * (r - r2) / (r3 - r2)) *
                 (1.0F - g.top_light * b / (r + 1e-6F));
        const float strut_d = std::min(f, 1.0F - f) * rad_per_sector * r - strut_half;
        panel = g.strut_grey + (panel - g.strut_grey) * ramp(strut_d * inv_s);
        if (seam) {
          const float seam_d = std::fabs(r - seam_r) - seam_half;
          panel = g.seam_grey + (panel - g.seam_grey) * ramp(seam_d * inv_s);
        }
        v += (panel - g.collar_grey) * w_canopy;
        v += (rim - panel) * w_rim;
      } else {
        v += (rim - g.collar_grey) * w_rim;
      }
      const float bg = row[x];
      const float out_v = bg + alpha * (v - bg);
      row[x] = static_cast<std::uint8_t>(std::clamp(out_v + 0.5F, 0.0F, 255.0F));
      if (alpha >= 0.5F) {
        const bool masked = probe_mask_[i] != 0;
        ++counts.inside;
        if (masked) ++counts.occluded;
        if (r < r1) {
          ++counts.centre;
          if (masked) ++counts.centre_occluded;
        }
      }
    }
  }
}

void SceneRenderer::blur_region(imaging::ImageU8 out, const imaging::Rect& box, double bx,
                                double by) {
  const double len = std::hypot(bx, by);
  if (len < 0.75) return;
  const int taps = std::clamp(static_cast<int>(std::ceil(len)) + 1, 2, kMaxBlurTaps);
  int ox[kMaxBlurTaps];
  int oy[kMaxBlurTaps];
  for (int k = 0; k < taps; ++k) {
    const double f = static_cast<double>(k) / (taps - 1) - 0.5;
    ox[k] = static_cast<int>(std::lround(f * bx));
    oy[k] = static_cast<int>(std::lround(f * by));
  }
  const int pad = static_cast<int>(std::ceil(0.5 * len)) + 1;
  const imaging::Rect r = imaging::intersect(
      imaging::Rect{box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad},
      out.bounds());
  if (r.empty()) return;
  scratch_.resize(static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height));
  for (int y = 0; y < r.height; ++y) {
    std::memcpy(&scratch_[static_cast<std::size_t>(y) * static_cast<std::size_t>(r.width)],
                out.row(r.y + y) + r.x, static_cast<std::size_t>(r.width));
  }
  const int inv = (1 << 16) / taps;
  for (int y = 0; y < r.height; ++y) {
    std::uint8_t* dst = out.row(r.y + y) + r.x;
    for (int x = 0; x < r.width; ++x) {
      int sum = 0;
      for (int k = 0; k < taps; ++k) {
        const int sx = std::clamp(x + ox[k], 0, r.width - 1);
        const int sy = std::clamp(y + oy[k], 0, r.height - 1);
        sum += scratch_[static_cast<std::size_t>(sy) * static_cast<std::size_t>(r.width) +
                        static_cast<std::size_t>(sx)];
      }
      dst[x] = static_cast<std::uint8_t>(std::min(255, (sum * inv + (1 << 15)) >> 16));
    }
  }
}

void SceneRenderer::finish(imaging::ImageU8 out, double gain, int frame_index) const {
  const int w = width();
  const int h = height();
  if (!setup_.effects.enabled) {
    for (int y = 0; y < h; ++y) {
      std::uint8_t* row = out.row(y);
      const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      for (int x = 0; x < w; ++x) {
        if (probe_mask_[base + static_cast<std::size_t>(x)] != 0) {
          row[x] = probe_grey_[base + static_cast<std::size_t>(x)];
        }
      }
    }
    return;
  }
  // Noise sigma by (pre-noise) grey level.
  float sigma[256];
  for (int v = 0; v < 256; ++v) {
    sigma[v] =
        static_cast<float>(setup_.effects.read_noise_grey +
                           setup_.effects.shot_noise_gain * std::sqrt(static_cast<double>(v)));
  }
  Rng rng(derive_seed(setup_.seed ^ 0xA5A5A5A5ULL, static_cast<std::uint64_t>(frame_index)));
  const auto g = static_cast<float>(gain);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = out.row(y);
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const std::size_t off = rng.next_u64() % (noise_.size() - static_cast<std::size_t>(w));
    const float* nz = noise_.data() + off;
    const std::uint8_t* mask = probe_mask_.data() + base;
    const std::uint8_t* probe = probe_grey_.data() + base;
    const float* vig = vignette_.data() + base;
    for (int x = 0; x < w; ++x) {
      const float src = mask[x] != 0 ? probe[x] : row[x];
      const float v = std::min(255.0F, src * g * vig[x]);
      const float o = v + nz[x] * sigma[static_cast<int>(v)];
      row[x] = static_cast<std::uint8_t>(std::clamp(o + 0.5F, 0.0F, 255.0F));
    }
  }
}

}  // namespace aarvis::sim
