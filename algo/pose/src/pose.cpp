#include "aarvis/pose/pose.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace aarvis::pose {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

bool finite2(const Eigen::Vector2d& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

bool config_valid(const PoseConfig& cfg) noexcept {
  return std::isfinite(cfg.drogue_diameter_m) && cfg.drogue_diameter_m > 0.0 &&
         std::isfinite(cfg.pixel_sigma) && cfg.pixel_sigma >= 0.0 &&
         cfg.extrinsic.R_probe_cam.allFinite() && cfg.extrinsic.t_probe_cam.allFinite();
}

// Hartley conditioning: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d conditioning(const Eigen::Vector2d (&p)[4]) noexcept {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (int i = 0; i < 4; ++i) m += p[i];
  m /= 4.0;
  double mean_dist = 0.0;
  for (int i = 0; i < 4; ++i) mean_dist += (p[i] - m).norm();
  mean_dist /= 4.0;
  const double s = mean_dist > 0.0 ? std::sqrt(2.0) / mean_dist : 1.0;
  Eigen::Matrix3d T;
  T << s, 0.0, -s * m.x(), 0.0, s, -s * m.y(), 0.0, 0.0, 1.0;
  return T;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

// True if any 3 of the 4 (conditioned, mean distance sqrt 2) points are
// nearly collinear.
bool any_three_collinear(const Eigen::Vector2d (&p)[4]) noexcept {
  constexpr double kMinArea = 1e-9;
  for (int skip = 0; skip < 4; ++skip) {
    Eigen::Vector2d q[3];
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      if (i != skip) q[n++] = p[i];
    }
    if (std::fabs(cross2(q[1] - q[0], q[2] - q[0])) < kMinArea) return true;
  }
  return false;
}

Eigen::Vector2d apply(const Eigen::Matrix3d& T, const Eigen::Vector2d& p) noexcept {
  const Eigen::Vector3d h = T * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return h.head<2>() / h.z();
}

// Core of the paper's pose: distorted pixel corners -> t (camera frame) and
// the plane normal towards the camera.
PoseStatus solve_homography(const CameraModel& cam, double side, const Eigen::Vector2d (&px)[4],
                            Eigen::Vector3d& t, Eigen::Vector3d& normal) noexcept {
  const double h = 0.5 * side;
  const Eigen::Vector2d world[4] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  Eigen::Vector2d image[4];
  for (int i = 0; i < 4; ++i) image[i] = cam.undistort_pixel(px[i]);
  Eigen::Matrix3d H;
  if (!homography_dlt4(world, image, H)) return PoseStatus::Degenerate;
  // Eq. 14: K^-1 H = lambda [r1 r2 t].
  const Eigen::Matrix3d M = cam.K_inverse() * H;
  const double n1 = M.col(0).norm();
  const double n2 = M.col(1).norm();
  if (!(n1 > 0.0) || !(n2 > 0.0) || !std::isfinite(n1 * n2)) return PoseStatus::Degenerate;
  double lambda = std::sqrt(n1 * n2);
  if (M(2, 2) < 0.0) lambda = -lambda;  // the sign that puts the drogue in front
  const Eigen::Vector3d r1 = M.col(0) / lambda;
  const Eigen::Vector3d r2 = M.col(1) / lambda;
  t = M.col(2) / lambda;
  if (!t.allFinite() || !(t.z() > 0.0)) return PoseStatus::BehindCamera;
  for (int i = 0; i < 4; ++i) {  // every corner in front, not only the centre
    if (!((r1 * world[i].x() + r2 * world[i].y() + t).z() > 0.0)) return PoseStatus::BehindCamera;
  }
  const Eigen::Vector3d r3 = r1.cross(r2);
  const double r3n = r3.norm();
  if (!(r3n > 0.0)) return PoseStatus::Degenerate;
  normal = -r3 / r3n;
  return PoseStatus::Ok;
}

void finish(const CameraModel& cam, const PoseConfig& cfg, PoseEstimate& out) noexcept {
  out.t_probe = cfg.extrinsic.to_probe(out.t_cam);
  out.cov_probe = cfg.extrinsic.covariance_to_probe(out.cov_cam);
  for (int i = 0; i < 3; ++i) {
    out.sigma_cam(i) = std::sqrt(std::fmax(out.cov_cam(i, i), 0.0));
    out.sigma_probe(i) = std::sqrt(std::fmax(out.cov_probe(i, i), 0.0));
  }
  const double tn = out.t_cam.norm();
  const double c = tn > 0.0 ? -out.normal_cam.dot(out.t_cam) / tn : 1.0;
  out.inclination_rad = std::acos(std::fmin(1.0, std::fmax(-1.0, c)));
  out.centre_px = cam.project(out.t_cam);
}

Eigen::Matrix3d conic_matrix(const Vec6& th) noexcept {
  Eigen::Matrix3d C;
  C << th(0), 0.5 * th(1), 0.5 * th(3), 0.5 * th(1), th(2), 0.5 * th(4), 0.5 * th(3), 0.5 * th(4),
      th(5);
  return C;
}

Vec6 monomials(const Eigen::Vector2d& p) noexcept {
  Vec6 xi;
  xi << p.x() * p.x(), p.x() * p.y(), p.y() * p.y(), p.x(), p.y(), 1.0;
  return xi;
}

// Picks, of the two circle solutions, the one whose normal is nearest ref.
int nearest(const CircleSolutions& s, const Eigen::Vector3d& ref) noexcept {
  return s.normal[0].dot(ref) >= s.normal[1].dot(ref) ? 0 : 1;
}

double inclination(const Eigen::Vector3d& normal, const Eigen::Vector3d& centre) noexcept {
  const double c = -normal.dot(centre) / centre.norm();
  return std::acos(std::fmin(1.0, std::fmax(-1.0, c)));
}

}  // namespace

const char* to_string(PoseStatus s) noexcept {
  switch (s) {
    case PoseStatus::Ok:
      return "ok";
    case PoseStatus::InvalidCamera:
      return "invalid camera intrinsics";
    case PoseStatus::InvalidConfig:
      return "invalid pose configuration";
    case PoseStatus::InvalidRoi:
      return "empty or negative ROI";
    case PoseStatus::NonFinite:
      return "non-finite input coordinate";
    case PoseStatus::Degenerate:
      return "degenerate geometry (collinear points or singular homography)";
    case PoseStatus::TooFewPoints:
      return "too few contour points for an ellipse fit";
    case PoseStatus::TooManyPoints:
      return "more contour points than kMaxEllipsePoints";
    case PoseStatus::NotAnEllipse:
      return "fitted conic is not a real ellipse";
    case PoseStatus::BehindCamera:
      return "solution behind the camera";
  }
  return "unknown pose status";
}

RoiBox roi_from_rect(int x, int y, int width, int height) noexcept {
  RoiBox b;
  b.x0 = x;
  b.y0 = y;
  b.x1 = static_cast<double>(x) + width;
  b.y1 = static_cast<double>(y) + height;
  return b;
}

bool homography_dlt4(const Eigen::Vector2d (&world)[4], const Eigen::Vector2d (&image)[4],
                     Eigen::Matrix3d& H) noexcept {
  for (int i = 0; i < 4; ++i) {
    if (!finite2(world[i]) || !finite2(image[i])) return false;
  }
  const Eigen::Matrix3d Tw = conditioning(world);
  const Eigen::Matrix3d Ti = conditioning(image);
  Eigen::Vector2d w[4];
  Eigen::Vector2d m[4];
  for (int i = 0; i < 4; ++i) {
    w[i] = apply(Tw, world[i]);
    m[i] = apply(Ti, image[i]);
  }
  if (any_three_collinear(w) || any_three_collinear(m)) return false;
  // Two rows per correspondence of A h = 0 (h = H row-major); the ninth row
  // stays zero so that the SVD is square and fixed-size.
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
  for (Eigen::Index i = 0; i < 4; ++i) {
    const Eigen::RowVector3d X(w[i].x(), w[i].y(), 1.0);
    const double u = m[i].x();
    const double v = m[i].y();
    A.block<1, 3>(2 * i, 3) = -X;
    A.block<1, 3>(2 * i, 6) = v * X;
    A.block<1, 3>(2 * i + 1, 0) = X;
    A.block<1, 3>(2 * i + 1, 6) = -u * X;
  }
  // GCC 12 at -O2 reports JacobiSVD's fixed-size members as maybe
  // uninitialised (a false positive: compute() writes them all).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
  const Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(A, Eigen::ComputeFullV);
  const double sv0 = svd.singularValues()(0);
  const double sv7 = svd.singularValues()(7);
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
  if (!(sv7 > 1e-10 * sv0)) return false;
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  H = Ti.inverse() * Hn * Tw;
  const double scale = H.norm();
  if (!(scale > 0.0) || !H.allFinite()) return false;
  H /= scale;
  return true;
}

PoseStatus homography_pose(const CameraModel& cam, const PoseConfig& cfg,
                           const Eigen::Vector2d (&corners_px)[4], PoseEstimate& out) noexcept {
  if (!cam.valid()) return PoseStatus::InvalidCamera;
  if (!config_valid(cfg)) return PoseStatus::InvalidConfig;
  for (int i = 0; i < 4; ++i) {
    if (!finite2(corners_px[i])) return PoseStatus::NonFinite;
  }
  PoseEstimate e;
  e.estimator = Estimator::Homography;
  const PoseStatus st =
      solve_homography(cam, cfg.drogue_diameter_m, corners_px, e.t_cam, e.normal_cam);
  if (st != PoseStatus::Ok) return st;
  // Covariance: central differences with step +-sigma on each of the 8
  // corner coordinates (independent noise sigma): C = sum_j d_j d_j^T,
  // d_j = (t(x + sigma e_j) - t(x - sigma e_j)) / 2.
  const double s = cfg.pixel_sigma;
  if (s > 0.0) {
    for (int j = 0; j < 8; ++j) {
      Eigen::Vector2d plus[4] = {corners_px[0], corners_px[1], corners_px[2], corners_px[3]};
      Eigen::Vector2d minus[4] = {corners_px[0], corners_px[1], corners_px[2], corners_px[3]};
      plus[j / 2](j % 2) += s;
      minus[j / 2](j % 2) -= s;
      Eigen::Vector3d tp;
      Eigen::Vector3d tm;
      Eigen::Vector3d n;
      if (solve_homography(cam, cfg.drogue_diameter_m, plus, tp, n) != PoseStatus::Ok ||
          solve_homography(cam, cfg.drogue_diameter_m, minus, tm, n) != PoseStatus::Ok) {
        return PoseStatus::Degenerate;
      }
      const Eigen::Vector3d d = 0.5 * (tp - tm);
      e.cov_cam += d * d.transpose();
    }
  }
  finish(cam, cfg, e);
  out = e;
  return PoseStatus::Ok;
}

PoseStatus homography_pose(const CameraModel& cam, const PoseConfig& cfg, const RoiBox& roi,
                           PoseEstimate& out) noexcept {
  if (!cam.valid()) return PoseStatus::InvalidCamera;
  if (!config_valid(cfg)) return PoseStatus::InvalidConfig;
  const double edges[4] = {roi.x0, roi.y0, roi.x1, roi.y1};
  for (const double v : edges) {
    if (!std::isfinite(v)) return PoseStatus::NonFinite;
  }
  if (!(roi.x1 > roi.x0) || !(roi.y1 > roi.y0)) return PoseStatus::InvalidRoi;
  // Corner -> centre coordinates (OpenCV), TL, TR, BR, BL.
  const auto corners = [](const double(&e)[4], Eigen::Vector2d(&c)[4]) noexcept {
    c[0] = {e[0] - 0.5, e[1] - 0.5};
    c[1] = {e[2] - 0.5, e[1] - 0.5};
    c[2] = {e[2] - 0.5, e[3] - 0.5};
    c[3] = {e[0] - 0.5, e[3] - 0.5};
  };
  Eigen::Vector2d c[4];
  corners(edges, c);
  PoseEstimate e;
  e.estimator = Estimator::Homography;
  const PoseStatus st = solve_homography(cam, cfg.drogue_diameter_m, c, e.t_cam, e.normal_cam);
  if (st != PoseStatus::Ok) return st;
  // Covariance: independent noise sigma on each of the 4 box edges.
  const double s = cfg.pixel_sigma;
  if (s > 0.0) {
    for (int j = 0; j < 4; ++j) {
      double ep[4] = {edges[0], edges[1], edges[2], edges[3]};
      double em[4] = {edges[0], edges[1], edges[2], edges[3]};
      ep[j] += s;
      em[j] -= s;
      Eigen::Vector2d cp[4];
      Eigen::Vector2d cm[4];
      corners(ep, cp);
      corners(em, cm);
      Eigen::Vector3d tp;
      Eigen::Vector3d tm;
      Eigen::Vector3d n;
      if (solve_homography(cam, cfg.drogue_diameter_m, cp, tp, n) != PoseStatus::Ok ||
          solve_homography(cam, cfg.drogue_diameter_m, cm, tm, n) != PoseStatus::Ok) {
        return PoseStatus::Degenerate;
      }
      const Eigen::Vector3d d = 0.5 * (tp - tm);
      e.cov_cam += d * d.transpose();
    }
  }
  finish(cam, cfg, e);
  out = e;
  return PoseStatus::Ok;
}

PoseStatus fit_conic(const CameraModel& cam, const Contour& contour, double pixel_sigma,
                     ConicFit& fit) noexcept {
  if (!cam.valid()) return PoseStatus::InvalidCamera;
  if (contour.count < kMinEllipsePoints || contour.points == nullptr) {
    return PoseStatus::TooFewPoints;
  }
  if (contour.count > kMaxEllipsePoints) return PoseStatus::TooManyPoints;
  const int n = contour.count;
  // Pass 1: centroid and RMS radius of the undistorted points (conditioning).
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& px = contour.points[i];
    if (!finite2(px)) return PoseStatus::NonFinite;
    const Eigen::Vector2d u = cam.undistort_to_normalized(px);
    sum += u;
    sum2 += u.squaredNorm();
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Vector2d mean = sum * inv_n;
  const double var = sum2 * inv_n - mean.squaredNorm();
  if (!(var > 1e-24)) return PoseStatus::Degenerate;
  const double s = std::sqrt(2.0 / var);
  Eigen::Matrix3d T;
  T << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;
  // Pass 2: scatter matrix of the conditioned monomials.
  Mat6 S = Mat6::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = s * (cam.undistort_to_normalized(contour.points[i]) - mean);
    const Vec6 xi = monomials(p);
    S.selfadjointView<Eigen::Upper>().rankUpdate(xi);
  }
  S = S.selfadjointView<Eigen::Upper>();
  // Direct ellipse-specific fit (Fitzgibbon), Halir and Flusser's form.
  const Eigen::Matrix3d S1 = S.block<3, 3>(0, 0);
  const Eigen::Matrix3d S2 = S.block<3, 3>(0, 3);
  const Eigen::Matrix3d S3 = S.block<3, 3>(3, 3);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu3(S3);
  if (!lu3.isInvertible()) return PoseStatus::Degenerate;
  const Eigen::Matrix3d Tq = -lu3.solve(S2.transpose());
  const Eigen::Matrix3d Mr = S1 + S2 * Tq;
  Eigen::Matrix3d Mc;
  Mc.row(0) = 0.5 * Mr.row(2);
  Mc.row(1) = -Mr.row(1);
  Mc.row(2) = 0.5 * Mr.row(0);
  const Eigen::EigenSolver<Eigen::Matrix3d> es(Mc);
  if (es.info() != Eigen::Success) return PoseStatus::NotAnEllipse;
  bool found = false;
  Vec6 best = Vec6::Zero();
  double best_cost = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a1 = es.eigenvectors().col(k).real();
    if (!(4.0 * a1(0) * a1(2) - a1(1) * a1(1) > 0.0)) continue;
    Vec6 th;
    th.head<3>() = a1;
    th.tail<3>() = Tq * a1;
    const double nrm = th.norm();
    if (!(nrm > 0.0)) continue;
    th /= nrm;
    const double cost = th.dot(S * th);
    if (!found || cost < best_cost) {
      found = true;
      best = th;
      best_cost = cost;
    }
  }
  if (!found || !best.allFinite()) return PoseStatus::NotAnEllipse;
  // Pass 3: first-order covariance of theta. For an algebraic fit,
  // S dtheta = -dS theta to first order, so
  //   cov = S+ (sum_i xi xi^T var(xi_i . theta)) S+,
  // var(xi . theta) = sigma^2 |(s A_i)^T g_i|^2, g = d(xi . theta)/dp and A_i
  // the undistortion Jacobian d(normalised)/d(pixel). S+ drops the direction
  // of theta itself (the fit's scale, to which the pose is blind).
  Mat6 W = Mat6::Zero();
  double res2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& px = contour.points[i];
    const Eigen::Vector2d p = s * (cam.undistort_to_normalized(px) - mean);
    const Vec6 xi = monomials(p);
    const Eigen::Vector2d g(2.0 * best(0) * p.x() + best(1) * p.y() + best(3),
                            best(1) * p.x() + 2.0 * best(2) * p.y() + best(4));
    const Eigen::Vector2d gp = s * (cam.undistort_jacobian(px).transpose() * g);
    const double gp2 = gp.squaredNorm();
    W.selfadjointView<Eigen::Upper>().rankUpdate(xi, gp2);
    const double r = xi.dot(best);
    if (gp2 > 0.0) res2 += r * r / gp2;  // squared distance in pixels
  }
  W = W.selfadjointView<Eigen::Upper>();
  const Eigen::SelfAdjointEigenSolver<Mat6> eS(S);
  Mat6 Sp = Mat6::Zero();
  for (int k = 1; k < 6; ++k) {  // eigenvalues ascending: k = 0 is theta
    const double ev = eS.eigenvalues()(k);
    if (ev > 0.0) Sp += eS.eigenvectors().col(k) * eS.eigenvectors().col(k).transpose() / ev;
  }
  fit.theta = best;
  fit.cov6 = pixel_sigma * pixel_sigma * (Sp * W * Sp);
  fit.C = T.transpose() * conic_matrix(best) * T;  // conic in normalised coordinates
  fit.rms_residual_px = std::sqrt(res2 * inv_n);
  // Conditioning transform, kept for the covariance propagation.
  fit.T = T;
  return PoseStatus::Ok;
}

bool circle_from_conic(const Eigen::Matrix3d& C_in, double radius, CircleSolutions& sol) noexcept {
  if (!C_in.allFinite() || !(radius > 0.0)) return false;
  const Eigen::Matrix3d Cs = 0.5 * (C_in + C_in.transpose());
  const double scale = Cs.norm();
  if (!(scale > 0.0)) return false;
  Eigen::Matrix3d C = Cs / scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.info() != Eigen::Success) return false;
  Eigen::Vector3d ev = es.eigenvalues();  // ascending
  Eigen::Matrix3d V = es.eigenvectors();
  // Arrange l1 >= l2 > 0 > l3 (a real elliptic cone has signature (2, 1)).
  double l1 = 0;
  double l2 = 0;
  double l3 = 0;
  Eigen::Vector3d v1;
  Eigen::Vector3d v2;
  Eigen::Vector3d v3;
  if (ev(0) < 0.0 && ev(1) > 0.0) {
    l3 = ev(0), l2 = ev(1), l1 = ev(2);
    v3 = V.col(0), v2 = V.col(1), v1 = V.col(2);
  } else if (ev(1) < 0.0 && ev(2) > 0.0) {
    C = -C;
    l3 = -ev(2), l2 = -ev(1), l1 = -ev(0);
    v3 = V.col(2), v2 = V.col(1), v1 = V.col(0);
  } else {
    return false;
  }
  if (v3.z() < 0.0) v3 = -v3;  // cone axis forwards
  const double den = l1 - l3;
  const double a = std::sqrt(std::fmax(0.0, (l1 - l2) / den));
  const double b = std::sqrt(std::fmax(0.0, (l2 - l3) / den));
  for (int k = 0; k < 2; ++k) {
    // Plane normal (away from the camera) of one of the two circular sections.
    Eigen::Vector3d n = (k == 0 ? a : -a) * v1 + b * v3;
    n.normalize();
    // Orthonormal in-plane basis; on the plane n.X = d the cone reads
    // mu |q|^2 + 2 d g.q + d^2 nCn = 0 in plane coordinates q, a circle of
    // centre -d g / mu and radius d rho, rho^2 = |g|^2 / mu^2 - nCn / mu.
    const Eigen::Vector3d e1 = n.unitOrthogonal();
    const Eigen::Vector3d e2 = n.cross(e1);
    const double mu = 0.5 * (e1.dot(C * e1) + e2.dot(C * e2));
    const Eigen::Vector2d g(e1.dot(C * n), e2.dot(C * n));
    const double q = n.dot(C * n);
    if (!(std::fabs(mu) > 0.0)) return false;
    const double rho2 = g.squaredNorm() / (mu * mu) - q / mu;
    if (!(rho2 > 0.0)) return false;
    const double d = radius / std::sqrt(rho2);
    Eigen::Vector3d centre = d * (n - (g.x() * e1 + g.y() * e2) / mu);
    if (centre.z() < 0.0) {
      centre = -centre;
      n = -n;
    }
    if (!(centre.z() > 0.0) || !centre.allFinite()) return false;
    sol.normal[k] = -n;  // towards the camera
    sol.centre[k] = centre;
  }
  return true;
}

PoseStatus ellipse_pose(const CameraModel& cam, const PoseConfig& cfg, const EllipseInput& in,
                        PoseEstimate& out) noexcept {
  if (!cam.valid()) return PoseStatus::InvalidCamera;
  if (!config_valid(cfg) || !std::isfinite(in.outer_radius_m) || !(in.outer_radius_m > 0.0)) {
    return PoseStatus::InvalidConfig;
  }
  ConicFit outer;
  PoseStatus st = fit_conic(cam, in.outer, cfg.pixel_sigma, outer);
  if (st != PoseStatus::Ok) return st;
  if (!(outer.rms_residual_px <= cfg.max_ellipse_rms_px)) return PoseStatus::NotAnEllipse;
  CircleSolutions so;
  if (!circle_from_conic(outer.C, in.outer_radius_m, so)) return PoseStatus::NotAnEllipse;

  PoseEstimate e;
  e.estimator = Estimator::Ellipse;
  e.has_orientation = true;
  int pick = 0;
  bool decided = false;
  if (in.inner.count > 0) {
    ConicFit inner;
    if (fit_conic(cam, in.inner, cfg.pixel_sigma, inner) == PoseStatus::Ok &&
        inner.rms_residual_px <= cfg.max_ellipse_rms_px) {
      // Concentric circles share their centre, whose image is the pole of
      // the plane's vanishing line n w.r.t. either conic: C_o^-1 n and
      // C_i^-1 n agree only for the true normal.
      const Eigen::FullPivLU<Eigen::Matrix3d> lo(outer.C);
      const Eigen::FullPivLU<Eigen::Matrix3d> li(inner.C);
      if (lo.isInvertible() && li.isInvertible()) {
        double err[2] = {0.0, 0.0};
        for (int k = 0; k < 2; ++k) {
          const Eigen::Vector3d po = lo.solve(so.normal[k]);
          const Eigen::Vector3d pi = li.solve(so.normal[k]);
          err[k] = (po.head<2>() / po.z() - pi.head<2>() / pi.z()).norm();
        }
        pick = err[0] <= err[1] ? 0 : 1;
        e.disambiguation = Disambiguation::Concentric;
        decided = true;
      }
    }
  }
  if (!decided && in.previous_normal != nullptr && in.previous_normal->allFinite()) {
    pick = nearest(so, *in.previous_normal);
    e.disambiguation = Disambiguation::Temporal;
    decided = true;
  }
  if (!decided) {
    pick =
        inclination(so.normal[0], so.centre[0]) <= inclination(so.normal[1], so.centre[1]) ? 0 : 1;
    e.disambiguation = Disambiguation::Unresolved;
  }
  if (so.normal[0].dot(so.normal[1]) > 1.0 - 1e-12) e.disambiguation = Disambiguation::None;
  e.t_cam = so.centre[pick];
  e.normal_cam = so.normal[pick];
  e.alt_t_cam = so.centre[1 - pick];
  e.alt_normal_cam = so.normal[1 - pick];

  // Covariance: the conic covariance propagated through the closed form,
  // with +-1 sigma central differences along each principal axis of cov6
  // (statistically linearised first order: it stays meaningful near
  // fronto-parallel, where the normal is not differentiable).
  if (cfg.pixel_sigma > 0.0) {
    const Eigen::SelfAdjointEigenSolver<Mat6> ec(outer.cov6);
    for (int k = 1; k < 6; ++k) {
      const double ev = ec.eigenvalues()(k);
      if (!(ev > 0.0)) continue;
      const Vec6 dth = std::sqrt(ev) * ec.eigenvectors().col(k);
      CircleSolutions sp;
      CircleSolutions sm;
      if (!circle_from_conic(outer.T.transpose() * conic_matrix(outer.theta + dth) * outer.T,
                             in.outer_radius_m, sp) ||
          !circle_from_conic(outer.T.transpose() * conic_matrix(outer.theta - dth) * outer.T,
                             in.outer_radius_m, sm)) {
        return PoseStatus::NotAnEllipse;
      }
      const Eigen::Vector3d d =
          0.5 * (sp.centre[nearest(sp, e.normal_cam)] - sm.centre[nearest(sm, e.normal_cam)]);
      e.cov_cam += d * d.transpose();
    }
  }
  finish(cam, cfg, e);
  out = e;
  return st;
}

PoseStatus DroguePoseEstimator::estimate(const PoseInput& in, PoseEstimate& out) noexcept {
  if (which_ == Estimator::Homography) return homography_pose(cam_, cfg_, in.roi, out);
  EllipseInput ei = in.ellipse;
  if (ei.previous_normal == nullptr && have_last_normal_) ei.previous_normal = &last_normal_;
  const PoseStatus st = ellipse_pose(cam_, cfg_, ei, out);
  if (st == PoseStatus::Ok) {
    last_normal_ = out.normal_cam;
    have_last_normal_ = true;
  }
  return st;
}

}  // namespace aarvis::pose
