#include "aarvis/sim/receiver_approach.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "aarvis/sim/lqr.hpp"
#include "aarvis/sim/random.hpp"

namespace aarvis::sim {
namespace {

// Camera axes from body axes: camera x = body y, camera y = body z,
// camera z = body x (the inverse of the paper's pR_c).
Eigen::Matrix3d camera_from_body() {
  Eigen::Matrix3d r;
  r << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return r;
}

Eigen::Matrix3d world_from_body(const Eigen::Vector3d& euler) {
  return (Eigen::AngleAxisd(euler(2), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(euler(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(euler(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// LQR weights (Bryson's rule: 1 / acceptable deviation^2).
Eigen::MatrixXd state_weights() {
  Eigen::VectorXd q(rx::kStates);
  // x, y, z (m)  u, v, w (m/s)  p, q, r (rad/s)  phi, theta, psi (rad)
  q << 1.0 / (0.15 * 0.15), 1.0 / (0.08 * 0.08), 1.0 / (0.08 * 0.08),  //
      1.0 / (0.5 * 0.5), 1.0 / (0.5 * 0.5), 1.0 / (0.5 * 0.5),         //
      1.0 / (0.2 * 0.2), 1.0 / (0.1 * 0.1), 1.0 / (0.1 * 0.1),         //
      1.0 / (0.1 * 0.1), 1.0 / (0.05 * 0.05), 1.0 / (0.05 * 0.05);
  return q.asDiagonal();
}

Eigen::MatrixXd input_weights() {
  Eigen::VectorXd r(rx::kInputs);
  r << 1.0 / (0.1 * 0.1), 1.0 / (0.1 * 0.1), 1.0 / (0.1 * 0.1), 1.0 / (0.3 * 0.3);
  return r.asDiagonal();
}

}  // namespace

ApproachConfig ApproachConfig::light(std::uint64_t seed) {
  ApproachConfig c;
  c.turbulence = DrydenParams::light();
  c.seed = seed;
  c.waypoints = {
      {Eigen::Vector3d(-6.0, 0.0, 0.0), 0.5, 0.30, 3.0},   // pre-contact, stabilise
      {Eigen::Vector3d(-1.0, 0.0, 0.0), 0.25, 0.30, 1.0},  // close in
      {Eigen::Vector3d(0.0, 0.0, 0.0), 0.12, 0.10, 0.0},   // contact
  };
  c.description = "6 m pre-contact approach to contact, light Dryden turbulence (sigma 0.74 m/s)";
  return c;
}

ApproachConfig ApproachConfig::moderate(std::uint64_t seed) {
  ApproachConfig c = light(seed);
  c.turbulence = DrydenParams::moderate();
  c.waypoints = {
      {Eigen::Vector3d(-6.0, 0.0, 0.0), 0.5, 0.35, 3.0},
      {Eigen::Vector3d(-4.0, 0.0, 0.0), 0.25, 0.40, 0.5},
      // Break-away below the drogue: the drogue leaves the field of view.
      {Eigen::Vector3d(-4.5, 0.0, 2.8), 1.0, 0.60, 3.0},
      {Eigen::Vector3d(-4.0, 0.0, 0.0), 0.8, 0.35, 1.5},
      {Eigen::Vector3d(-1.0, 0.0, 0.0), 0.25, 0.35, 1.0},
      {Eigen::Vector3d(0.0, 0.0, 0.0), 0.12, 0.15, 0.0},
  };
  c.description =
      "6 m pre-contact approach to contact, moderate Dryden turbulence (sigma 1.95 m/s), with a "
      "break-away below the drogue (drogue out of view for a few seconds)";
  return c;
}

ApproachConfig ApproachConfig::calm(std::uint64_t seed) {
  ApproachConfig c = light(seed);
  c.turbulence = DrydenParams::calm();
  c.description = "6 m pre-contact approach to contact in still air";
  return c;
}

ApproachRun fly_approach(const ApproachConfig& cfg, double rate_hz) {
  if (!(rate_hz > 0.0)) throw std::invalid_argument("fly_approach: rate must be > 0");
  if (cfg.waypoints.empty()) throw std::invalid_argument("fly_approach: no waypoints");
  const int sub = std::max(1, static_cast<int>(std::lround(240.0 / rate_hz)));
  const double dt = 1.0 / (rate_hz * sub);
  const ReceiverModel model = ReceiverModel::fighter();
  const DiscreteReceiver d = discretise(model, dt);
  const LqrResult lqr = lqr_discrete(d.Ad, d.Bd, state_weights(), input_weights());
  if (!lqr.converged) throw std::runtime_error("fly_approach: LQR Riccati did not converge");
  const Eigen::Matrix<double, rx::kInputs, rx::kStates> K = lqr.K;
  DrydenGust gust(cfg.turbulence, dt, derive_seed(cfg.seed, 1));

  // Probe tip relative to the centre of gravity, body axes.
  const Eigen::Vector3d tip_from_cg =
      cfg.camera_from_cg_m + camera_from_body().transpose() * cfg.probe.tip_cam();

  ReceiverState x = ReceiverState::Zero();
  x.head<3>() = cfg.start_tip_m - tip_from_cg;
  Eigen::Vector3d ref = cfg.start_tip_m;
  std::size_t wp = 0;
  double dwell = 0.0;
  const std::size_t last = cfg.waypoints.size() - 1;

  ApproachRun run;
  double t = 0.0;
  const auto max_frames = static_cast<long>(std::ceil(cfg.max_duration_s * rate_hz));
  ReceiverInput u = ReceiverInput::Zero();
  for (long frame = 0; frame < max_frames; ++frame) {
    const Eigen::Vector3d euler(x(rx::kPhi), x(rx::kTheta), x(rx::kPsi));
    ApproachSample s;
    s.t_s = static_cast<double>(frame) / rate_hz;
    s.tip_m = x.head<3>() + world_from_body(euler) * tip_from_cg;
    s.reference_m = ref;
    s.euler_rad = euler;
    s.gust_mps = gust.value();
    s.input = u;
    s.waypoint = static_cast<int>(wp);
    s.contact = run.contact_time_s >= 0.0;
    run.samples.push_back(s);
    if (run.contact_time_s >= 0.0 && s.t_s >= run.contact_time_s + cfg.hold_after_contact_s) break;

    for (int k = 0; k < sub; ++k) {
      const Waypoint& w = cfg.waypoints[wp];
      // Slew the reference toward the active waypoint.
      const Eigen::Vector3d to_go = w.tip_m - ref;
      const double dist = to_go.norm();
      Eigen::Vector3d ref_vel = Eigen::Vector3d::Zero();
      if (dist > w.speed_mps * dt) {
        ref_vel = to_go / dist * w.speed_mps;
        ref += ref_vel * dt;
      } else {
        ref = w.tip_m;
      }
      ReceiverState x_ref = ReceiverState::Zero();
      x_ref.head<3>() = ref - tip_from_cg;
      x_ref.segment<3>(rx::kU) = ref_vel;
      u = -K * (x - x_ref);
      u = u.cwiseMax(-model.input_limit).cwiseMin(model.input_limit);
      const Eigen::Vector3d g = gust.step();
      x = d.Ad * x + d.Bd * u + d.Ed * g;
      t += dt;

      // Switching logic.
      const Eigen::Vector3d e(x(rx::kPhi), x(rx::kTheta), x(rx::kPsi));
      const Eigen::Vector3d tip = x.head<3>() + world_from_body(e) * tip_from_cg;
      const bool arrived = ref == w.tip_m && (tip - w.tip_m).norm() <= w.tolerance_m;
      if (arrived) {
        dwell += dt;
        if (wp == last) {
          if (run.contact_time_s < 0.0) run.contact_time_s = t;
        } else if (dwell >= w.dwell_s) {
          ++wp;
          dwell = 0.0;
        }
      }
    }
  }
  return run;
}

Trajectory approach_trajectory(const ApproachConfig& cfg, const ApproachRun& run, double rate_hz) {
  const Eigen::Matrix3d c_b = camera_from_body();
  const Eigen::Vector3d tip_from_camera_body = c_b.transpose() * cfg.probe.tip_cam();
  Trajectory tr;
  tr.rate_hz = rate_hz;
  tr.samples.reserve(run.samples.size());
  for (const ApproachSample& s : run.samples) {
    const Eigen::Matrix3d w_b = world_from_body(s.euler_rad);
    const Eigen::Vector3d camera_world = s.tip_m - w_b * tip_from_camera_body;
    RelativePose p;
    p.t_s = s.t_s;
    // The drogue sits at the origin of the tanker frame, facing aft.
    p.drogue_cam = c_b * w_b.transpose() * (-camera_world);
    p.R_cam_drogue = c_b * w_b.transpose() * c_b.transpose();
    p.camera_yaw_rad = s.euler_rad(2);
    p.camera_pitch_rad = s.euler_rad(1);
    tr.samples.push_back(p);
  }
  return tr;
}

}  // namespace aarvis::sim
