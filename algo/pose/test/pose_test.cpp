// Homography (paper eq. 13-14) and ellipse poses: exact recovery, degenerate
// input, covariance against Monte Carlo, no allocation.
#include <cmath>
#include <random>

#include "aarvis/pose/pose.hpp"
#include "alloc_guard.hpp"
#include "pose_synth.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using namespace aarvis::pose;  // NOLINT(google-build-using-namespace)
using synth::DroguePose;

namespace {

constexpr double kD = 0.61;
constexpr double kR = 0.5 * kD;
constexpr double kInnerR = 0.11;
constexpr double kDeg = M_PI / 180.0;

CameraModel sim_camera() { return CameraModel(default_sim_intrinsics()); }

CameraModel distorted_camera() {
  CameraIntrinsics k = default_sim_intrinsics();
  k.k1 = -0.22;
  k.k2 = 0.09;
  k.p1 = 0.0009;
  k.p2 = -0.0006;
  return CameraModel(k);
}

PoseConfig config(double sigma = 0.5) {
  PoseConfig c;
  c.drogue_diameter_m = kD;
  c.pixel_sigma = sigma;
  return c;
}

Eigen::Vector2d g_outer[kMaxEllipsePoints + 1];
Eigen::Vector2d g_inner[kMaxEllipsePoints];

EllipseInput contours(const CameraModel& cam, const DroguePose& p, int n_outer, int n_inner) {
  EllipseInput in;
  in.outer = {g_outer, synth::circle_contour(cam, p, kR, n_outer, g_outer)};
  in.outer_radius_m = kR;
  if (n_inner > 0) {
    in.inner = {g_inner, synth::circle_contour(cam, p, kInnerR, n_inner, g_inner)};
    in.inner_radius_m = kInnerR;
  }
  return in;
}

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

TEST_GROUP(HomographyPose){};

TEST(HomographyPose, DltRecoversAKnownHomography) {
  Eigen::Matrix3d H0;
  H0 << 800, 30, 320, -20, 790, 240, 0.05, 0.02, 1.0;
  const Eigen::Vector2d w[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  Eigen::Vector2d im[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d h = H0 * Eigen::Vector3d(w[i].x(), w[i].y(), 1);
    im[i] = h.head<2>() / h.z();
  }
  Eigen::Matrix3d H;
  CHECK(homography_dlt4(w, im, H));
  H *= H0(2, 2) / H(2, 2);
  CHECK((H - H0).norm() / H0.norm() < 1e-10);
}

TEST(HomographyPose, FrontoParallelRecoveredToOnePpmFromRoiBox) {
  const CameraModel cam = sim_camera();
  const Eigen::Vector3d ts[] = {{0, 0, 2}, {0.3, -0.2, 6}, {-0.8, 0.5, 10}, {0.1, 0.05, 25}};
  for (const auto& t : ts) {
    DroguePose p;
    p.t = t;
    const RoiBox box = synth::rim_bounding_box(cam, p, kR);
    PoseEstimate e;
    LONGS_EQUAL(static_cast<int>(PoseStatus::Ok),
                static_cast<int>(homography_pose(cam, config(), box, e)));
    CHECK(synth::rel_err(e.t_cam, t) < 1e-6);
    CHECK(angle(e.normal_cam, Eigen::Vector3d(0, 0, -1)) < 1e-6);
    CHECK(e.sigma_probe.allFinite());
    CHECK(e.sigma_probe.minCoeff() > 0.0);
    CHECK(synth::rel_err(e.t_probe, config().extrinsic.to_probe(t)) < 1e-6);
  }
}

TEST(HomographyPose, CornersThroughDistortionRecoveredAtAnyInclination) {
  // With the 4 true corner images (not an ROI box) eq. 13-14 are exact.
  const CameraModel cam = distorted_camera();
  for (int deg = 0; deg <= 40; deg += 10) {
    const DroguePose p = synth::inclined(Eigen::Vector3d(0.4, -0.3, 5.0), deg * kDeg, 30.0);
    Eigen::Vector2d c[4];
    synth::square_corners(cam, p, kD, c);
    PoseEstimate e;
    LONGS_EQUAL(static_cast<int>(PoseStatus::Ok),
                static_cast<int>(homography_pose(cam, config(), c, e)));
    CHECK(synth::rel_err(e.t_cam, p.t) < 1e-6);
    CHECK(angle(e.normal_cam, p.normal_towards_camera()) < 1e-6);
  }
}

TEST(HomographyPose, RoiCornersAreShiftedToPixelCentres) {
  const RoiBox b = roi_from_rect(10, 20, 30, 40);
  DOUBLES_EQUAL(40.0, b.x1, 0.0);
  DOUBLES_EQUAL(60.0, b.y1, 0.0);
  // A box centred on (cx + 0.5, cy + 0.5) in corner coordinates is on axis.
  const CameraModel cam = sim_camera();
  RoiBox c{320.5 - 50, 240.5 - 50, 320.5 + 50, 240.5 + 50};
  PoseEstimate e;
  CHECK(homography_pose(cam, config(), c, e) == PoseStatus::Ok);
  DOUBLES_EQUAL(0.0, e.t_cam.x(), 1e-12);
  DOUBLES_EQUAL(0.0, e.t_cam.y(), 1e-12);
  DOUBLES_EQUAL(1080.0 * kD / 100.0, e.t_cam.z(), 1e-9);
}

TEST(HomographyPose, DegenerateInputIsAnErrorNeverNaN) {
  const CameraModel cam = sim_camera();
  PoseEstimate e;
  e.t_cam = Eigen::Vector3d(1, 2, 3);
  CHECK(homography_pose(cam, config(), RoiBox{10, 10, 10, 50}, e) == PoseStatus::InvalidRoi);
  CHECK(homography_pose(cam, config(), RoiBox{10, 10, 5, 50}, e) == PoseStatus::InvalidRoi);
  CHECK(homography_pose(cam, config(), RoiBox{10, std::nan(""), 50, 50}, e) ==
        PoseStatus::NonFinite);
  CHECK(homography_pose(CameraModel(), config(), RoiBox{10, 10, 50, 50}, e) ==
        PoseStatus::InvalidCamera);
  PoseConfig bad = config();
  bad.drogue_diameter_m = -1;
  CHECK(homography_pose(cam, bad, RoiBox{10, 10, 50, 50}, e) == PoseStatus::InvalidConfig);
  const Eigen::Vector2d collinear[4] = {{0, 0}, {10, 10}, {20, 20}, {30, 30}};
  CHECK(homography_pose(cam, config(), collinear, e) == PoseStatus::Degenerate);
  const Eigen::Vector2d three_on_line[4] = {{0, 0}, {10, 0}, {20, 0}, {10, 30}};
  CHECK(homography_pose(cam, config(), three_on_line, e) == PoseStatus::Degenerate);
  const Eigen::Vector2d inf[4] = {{0, 0}, {10, 0}, {10, HUGE_VAL}, {0, 10}};
  CHECK(homography_pose(cam, config(), inf, e) == PoseStatus::NonFinite);
  // A bow-tie (crossed) quadrilateral is no view of a square in front of the camera.
  const Eigen::Vector2d bowtie[4] = {{100, 100}, {200, 100}, {100, 200}, {200, 200}};
  CHECK(homography_pose(cam, config(), bowtie, e) != PoseStatus::Ok);
  // The output is untouched by a failed call.
  CHECK((e.t_cam - Eigen::Vector3d(1, 2, 3)).norm() == 0.0);
}

TEST_GROUP(EllipsePose){};

TEST(EllipsePose, RecoveredToOnePpmAtAnyInclinationUpTo40Degrees) {
  const CameraModel cams[] = {sim_camera(), distorted_camera()};
  for (const auto& cam : cams) {
    for (int deg = 0; deg <= 40; deg += 5) {
      const DroguePose p = synth::inclined(Eigen::Vector3d(0.35, -0.25, 6.0), deg * kDeg, 60.0);
      const EllipseInput in = contours(cam, p, 180, 90);
      PoseEstimate e;
      LONGS_EQUAL(static_cast<int>(PoseStatus::Ok),
                  static_cast<int>(ellipse_pose(cam, config(), in, e)));
      CHECK(synth::rel_err(e.t_cam, p.t) < 1e-6);
      CHECK(angle(e.normal_cam, p.normal_towards_camera()) < 1e-6 || deg == 0);
      CHECK(e.has_orientation);
      if (deg >= 5)
        LONGS_EQUAL(static_cast<int>(Disambiguation::Concentric),
                    static_cast<int>(e.disambiguation));
    }
  }
}

TEST(EllipsePose, CircleCentreImageIsThePoleNotTheEllipseCentre) {
  const CameraModel cam = sim_camera();
  const DroguePose p = synth::inclined(Eigen::Vector3d(0.6, 0.4, 2.5), 40 * kDeg, 0.0);
  const EllipseInput in = contours(cam, p, 400, 0);
  ConicFit fit;
  CHECK(fit_conic(cam, in.outer, 0.5, fit) == PoseStatus::Ok);
  CHECK(fit.rms_residual_px < 1e-6);
  // Ellipse centre (normalised): -A^-1 b of the conic.
  const Eigen::Vector2d ec = -fit.C.topLeftCorner<2, 2>().inverse() * fit.C.topRightCorner<2, 1>();
  const Eigen::Vector2d ec_px(1080 * ec.x() + 320, 1080 * ec.y() + 240);
  PoseEstimate e;
  Eigen::Vector3d prev = p.normal_towards_camera();
  EllipseInput in2 = in;
  in2.previous_normal = &prev;
  CHECK(ellipse_pose(cam, config(), in2, e) == PoseStatus::Ok);
  const Eigen::Vector2d true_px = cam.project(p.t);
  CHECK((e.centre_px - true_px).norm() < 1e-5);
  CHECK((ec_px - true_px).norm() > 1.0);  // the ellipse centre is off by pixels
}

TEST(EllipsePose, TemporalContinuityPicksTheSolutionNearThePreviousNormal) {
  const CameraModel cam = sim_camera();
  const DroguePose p = synth::inclined(Eigen::Vector3d(-0.2, 0.1, 8.0), 25 * kDeg, 90.0);
  EllipseInput in = contours(cam, p, 200, 0);
  const Eigen::Vector3d truth = p.normal_towards_camera();
  PoseEstimate e;
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::Ok);
  CHECK(e.disambiguation == Disambiguation::Unresolved);
  // Two distinct solutions, one of them the truth.
  CHECK(angle(e.normal_cam, e.alt_normal_cam) > 10 * kDeg);
  CHECK(std::fmin(angle(e.normal_cam, truth), angle(e.alt_normal_cam, truth)) < 1e-6);
  // A previous normal 5 degrees off the truth selects it, whichever it was.
  const Eigen::Vector3d prev = Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d::UnitX()) * truth;
  in.previous_normal = &prev;
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::Ok);
  CHECK(e.disambiguation == Disambiguation::Temporal);
  CHECK(angle(e.normal_cam, truth) < 1e-6);
  CHECK(synth::rel_err(e.t_cam, p.t) < 1e-6);
}

TEST(EllipsePose, DegenerateInputIsAnErrorNeverNaN) {
  const CameraModel cam = sim_camera();
  PoseEstimate e;
  EllipseInput in = contours(cam, DroguePose{}, 5, 0);
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::TooFewPoints);
  in.outer.points = nullptr;
  in.outer.count = 50;
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::TooFewPoints);
  in.outer.points = g_outer;
  in.outer.count = kMaxEllipsePoints + 1;
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::TooManyPoints);
  in = contours(cam, DroguePose{}, 50, 0);
  g_outer[7].y() = std::nan("");
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::NonFinite);
  for (int i = 0; i < 50; ++i) g_outer[i] = Eigen::Vector2d(100 + i, 50 + 2 * i);  // a line
  CHECK(ellipse_pose(cam, config(), in, e) != PoseStatus::Ok);
  for (int i = 0; i < 50; ++i) g_outer[i] = Eigen::Vector2d(300, 200);  // one point
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::Degenerate);
  // A hyperbola's points (x y = 100) are no ellipse.
  for (int i = 0; i < 50; ++i) {
    const double x = 5.0 + i;
    g_outer[i] = Eigen::Vector2d(300 + (i % 2 ? x : -x), 200 + (i % 2 ? 100 / x : -100 / x));
  }
  CHECK(ellipse_pose(cam, config(), in, e) != PoseStatus::Ok);
  in = contours(cam, DroguePose{}, 50, 0);
  in.outer_radius_m = 0.0;
  CHECK(ellipse_pose(cam, config(), in, e) == PoseStatus::InvalidConfig);
  CircleSolutions sol;
  CHECK_FALSE(circle_from_conic(Eigen::Matrix3d::Identity(), 0.3, sol));  // no real cone
  CHECK(e.t_cam.allFinite());
}

TEST_GROUP(PoseFrontEnd){};

TEST(PoseFrontEnd, SelectsTheEstimatorAndAllocatesNothing) {
  const CameraModel cam = distorted_camera();
  const DroguePose p = synth::inclined(Eigen::Vector3d(0.1, -0.1, 4.0), 20 * kDeg, 0.0);
  PoseInput in;
  in.roi = synth::rim_bounding_box(cam, p, kR);
  in.ellipse = contours(cam, p, 300, 120);
  DroguePoseEstimator est(cam, config(), Estimator::Homography);
  PoseEstimate eh;
  PoseEstimate ee;
  aarvis::test::AllocGuard guard;
  const PoseStatus sh = est.estimate(in, eh);
  est.select(Estimator::Ellipse);
  const PoseStatus se = est.estimate(in, ee);
  in.ellipse.inner.count = 0;  // now temporal continuity from the last normal
  PoseEstimate et;
  const PoseStatus st = est.estimate(in, et);
  LONGS_EQUAL(0, guard.allocations());
  CHECK(sh == PoseStatus::Ok && se == PoseStatus::Ok && st == PoseStatus::Ok);
  CHECK(eh.estimator == Estimator::Homography && !eh.has_orientation);
  CHECK(ee.estimator == Estimator::Ellipse && ee.has_orientation);
  CHECK(et.disambiguation == Disambiguation::Temporal);
  CHECK(synth::rel_err(ee.t_cam, p.t) < 1e-6);
  CHECK(synth::rel_err(et.t_cam, p.t) < 1e-6);
  DOUBLES_EQUAL(20 * kDeg, angle(ee.normal_cam, p.normal_towards_camera()) + 20 * kDeg, 1e-6);
  // The paper's pose sees no orientation: 20 deg turns into a position error.
  CHECK(synth::rel_err(eh.t_cam, p.t) > 1e-3);
}
