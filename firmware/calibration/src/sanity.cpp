// check_intrinsics: is a calibration physically plausible, and can the
// camera model invert its distortion over the whole image? The limits are
// in calibration.hpp; docs/calibration.md says why each has its value.
#include <cmath>

#include "aarvis/calibration/calibration.hpp"

namespace aarvis::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBisections = 200;  // halves [0, kMaxIdealRadius^2] below any double's spacing

double deg(double rad) noexcept { return rad * 180.0 / kPi; }

// c[0] + c[1] s + c[2] s^2 + c[3] s^3. The radial model is a cubic in
// s = r^2: the scale r_d / r = 1 + k1 s + k2 s^2 + k3 s^3 and the slope
// dr_d/dr = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3.
struct Cubic {
  double c[4];
  double operator()(double s) const noexcept { return c[0] + s * (c[1] + s * (c[2] + s * c[3])); }
};

// Splits [0, s_max] where the cubic's derivative changes sign: between two
// consecutive points of `pts` the cubic is monotonic, so its extremes and
// its first zero are found exactly rather than by sampling. Returns the
// point count (2 to 4): 0, the derivative's roots inside, s_max.
int monotonic_pieces(const Cubic& p, double s_max, double (&pts)[4]) noexcept {
  const double a = 3.0 * p.c[3];
  const double b = 2.0 * p.c[2];
  const double c = p.c[1];
  double roots[2] = {};
  int n = 0;
  if (a != 0.0) {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      // The stable form of the quadratic formula (no cancellation).
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      roots[n++] = q / a;
      if (q != 0.0) roots[n++] = c / q;
    }
  } else if (b != 0.0) {
    roots[n++] = -c / b;
  }
  if (n == 2 && roots[1] < roots[0]) {
    const double t = roots[0];
    roots[0] = roots[1];
    roots[1] = t;
  }
  int m = 0;
  pts[m++] = 0.0;
  for (int i = 0; i < n; ++i) {
    if (roots[i] > 0.0 && roots[i] < s_max) pts[m++] = roots[i];
  }
  pts[m++] = s_max;
  return m;
}

// The largest s before the cubic's first zero on (0, s_max], given p(0) > 0;
// or s_max if it has none there.
double positive_up_to(const Cubic& p, double s_max) noexcept {
  double pts[4];
  const int m = monotonic_pieces(p, s_max, pts);
  for (int i = 1; i < m; ++i) {
    if (p(pts[i]) > 0.0) continue;
    double lo = pts[i - 1];  // p(lo) > 0 >= p(hi), p monotonic between
    double hi = pts[i];
    for (int it = 0; it < kBisections && hi - lo > 0.0; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      if (p(mid) > 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  }
  return s_max;
}

// min and max of the cubic on [0, s_max].
void cubic_range(const Cubic& p, double s_max, double& lo, double& hi) noexcept {
  double pts[4];
  const int m = monotonic_pieces(p, s_max, pts);
  lo = hi = p(0.0);
  for (int i = 1; i < m; ++i) {
    lo = std::fmin(lo, p(pts[i]));
    hi = std::fmax(hi, p(pts[i]));
  }
}

CalibrationStatus implausible() noexcept { return CalibrationStatus::Implausible; }

// The radial checks. The slope is positive up to r_mono; the corner's r_d
// must lie below r_d(r_mono) for the corner to have a ray at all, and r_d / r
// must stay plausible on the way there.
CalibrationStatus check_radial(const pose::CameraIntrinsics& k, const char* name,
                               io::ErrorText& error, IntrinsicsSanity& q) noexcept {
  const Cubic scale{{1.0, k.k1, k.k2, k.k3}};
  const Cubic slope{{1.0, 3.0 * k.k1, 5.0 * k.k2, 7.0 * k.k3}};
  const double s_cap = kMaxIdealRadius * kMaxIdealRadius;
  const double s_mono = positive_up_to(slope, s_cap);
  const double r_mono = std::sqrt(s_mono);
  q.fold_r = s_mono < s_cap ? r_mono : 0.0;
  const double rd_reach = r_mono * scale(s_mono);
  if (!(q.corner_rd < rd_reach)) {
    if (q.fold_r > 0.0) {
      error.set(
          "%s: distortion_coefficients: radial distortion folds over at r = %.3f (dr_d/dr = 0, "
          "r_d = %.3f), inside the image (farthest corner at r_d = %.3f)",
          name, r_mono, rd_reach, q.corner_rd);
    } else {
      error.set(
          "%s: distortion_coefficients: no ray within 85 deg of the axis reaches the farthest "
          "image corner (r_d = %.3f; r_d only reaches %.3f)",
          name, q.corner_rd, rd_reach);
    }
    return implausible();
  }
  // The corner's ideal radius: r_d is increasing on [0, r_mono].
  double lo = 0.0;
  double hi = r_mono;
  for (int it = 0; it < kBisections; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (mid * scale(mid * mid) < q.corner_rd) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  q.corner_r = hi;
  cubic_range(scale, q.corner_r * q.corner_r, q.min_scale, q.max_scale);
  if (q.min_scale < kMinRadialScale || q.max_scale > kMaxRadialScale) {
    error.set(
        "%s: distortion_coefficients: radial scale r_d/r spans %.3g to %.3g inside the image, "
        "outside the plausible %g to %g",
        name, q.min_scale, q.max_scale, kMinRadialScale, kMaxRadialScale);
    return implausible();
  }
  return CalibrationStatus::Ok;
}

// The camera model's own undistortion (a fixed number of Newton steps) at
// every grid pixel, corners and edges included: it must end where the 2D
// distortion map (tangential terms included) does not fold, on a ray that
// projects back to the pixel.
CalibrationStatus check_round_trip(const pose::CameraIntrinsics& k, const char* name,
                                   io::ErrorText& error, IntrinsicsSanity& q) noexcept {
  const pose::CameraModel cam(k);
  constexpr int kLast = kRoundTripGrid - 1;
  for (int j = 0; j <= kLast; ++j) {
    for (int i = 0; i <= kLast; ++i) {
      const Eigen::Vector2d px(-0.5 + k.width * static_cast<double>(i) / kLast,
                               -0.5 + k.height * static_cast<double>(j) / kLast);
      const Eigen::Vector2d xn = cam.undistort_to_normalized(px);
      const Eigen::Vector2d back = cam.project(Eigen::Vector3d(xn.x(), xn.y(), 1.0));
      const double err = (back - px).norm();
      q.roundtrip_max_px = std::isfinite(err) ? std::fmax(q.roundtrip_max_px, err) : HUGE_VAL;
      const Eigen::Matrix2d jac = cam.distortion_jacobian(xn);
      const double det = jac(0, 0) * jac(1, 1) - jac(0, 1) * jac(1, 0);
      if (!(det > 0.0)) {
        error.set(
            "%s: distortion_coefficients: the distortion folds (Jacobian determinant %.3g) at "
            "pixel (%.1f, %.1f)",
            name, det, px.x(), px.y());
        return implausible();
      }
      if (!(err <= kMaxRoundTripPx)) {
        error.set(
            "%s: distortion_coefficients: undistorting pixel (%.1f, %.1f) does not converge: it "
            "projects back %.3g px off (limit %g px, %d iterations)",
            name, px.x(), px.y(), err, kMaxRoundTripPx, pose::CameraModel::kUndistortIterations);
        return implausible();
      }
    }
  }
  return CalibrationStatus::Ok;
}

}  // namespace

CalibrationStatus check_intrinsics(const pose::CameraIntrinsics& k, const char* name,
                                   io::ErrorText& error, IntrinsicsSanity* sanity) noexcept {
  IntrinsicsSanity local{};
  IntrinsicsSanity& q = sanity != nullptr ? *sanity : local;
  q = IntrinsicsSanity{};
  if (!pose::intrinsics_valid(k)) {
    error.set("%s: calibration is not valid (a value not finite, or fx, fy or the size <= 0)",
              name);
    return CalibrationStatus::BadValue;
  }
  const double w = k.width;
  const double h = k.height;
  // Pixel centres run 0..w-1, so the image spans [-0.5, w - 0.5].
  if (!(k.cx >= -0.5 && k.cx <= w - 0.5 && k.cy >= -0.5 && k.cy <= h - 0.5)) {
    error.set("%s: camera_matrix: principal point (%g, %g) is outside the %dx%d image", name, k.cx,
              k.cy, k.width, k.height);
    return implausible();
  }
  q.hfov_deg = deg(std::atan((k.cx + 0.5) / k.fx) + std::atan((w - 0.5 - k.cx) / k.fx));
  q.vfov_deg = deg(std::atan((k.cy + 0.5) / k.fy) + std::atan((h - 0.5 - k.cy) / k.fy));
  q.aspect = k.fy / k.fx;
  if (!(q.hfov_deg >= kMinFovDeg && q.hfov_deg <= kMaxFovDeg)) {
    error.set(
        "%s: camera_matrix: fx = %g gives a horizontal field of view of %.3g deg, outside the "
        "plausible %g to %g deg",
        name, k.fx, q.hfov_deg, kMinFovDeg, kMaxFovDeg);
    return implausible();
  }
  if (!(q.vfov_deg >= kMinFovDeg && q.vfov_deg <= kMaxFovDeg)) {
    error.set(
        "%s: camera_matrix: fy = %g gives a vertical field of view of %.3g deg, outside the "
        "plausible %g to %g deg",
        name, k.fy, q.vfov_deg, kMinFovDeg, kMaxFovDeg);
    return implausible();
  }
  if (!(q.aspect >= kMinAspect && q.aspect <= kMaxAspect)) {
    error.set("%s: camera_matrix: fy/fx = %.3g is outside the plausible %g to %g", name, q.aspect,
              kMinAspect, kMaxAspect);
    return implausible();
  }
  const double dx = std::fmax(k.cx + 0.5, w - 0.5 - k.cx) / k.fx;
  const double dy = std::fmax(k.cy + 0.5, h - 0.5 - k.cy) / k.fy;
  q.corner_rd = std::hypot(dx, dy);
  const CalibrationStatus s = check_radial(k, name, error, q);
  if (s != CalibrationStatus::Ok) return s;
  return check_round_trip(k, name, error, q);
}

}  // namespace aarvis::calibration
