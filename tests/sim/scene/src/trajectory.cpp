#include "aarvis/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <Eigen/Geometry>

#include "aarvis/sim/probe_geometry.hpp"

namespace aarvis::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// 1-D path through `points` at constant speed with linear accelerations of
// `ramp_s` at each end of every leg (trapezoidal speed profile).
class LegPath {
 public:
  LegPath(std::vector<double> points, double speed, double ramp_s)
      : points_(std::move(points)), speed_(speed), ramp_(ramp_s) {
    if (points_.size() < 2 || !(speed_ > 0.0)) throw std::invalid_argument("LegPath: bad legs");
    for (std::size_t i = 1; i < points_.size(); ++i) {
      const double d = std::fabs(points_[i] - points_[i - 1]);
      // Short legs: the ramp shrinks so the peak speed is reached at mid-leg.
      const double ramp = std::min(ramp_, d / speed_);
      durations_.push_back(d / speed_ + ramp);
      ramps_.push_back(ramp);
    }
  }
  double duration() const { return std::accumulate(durations_.begin(), durations_.end(), 0.0); }
  double at(double t) const {
    for (std::size_t i = 0; i < durations_.size(); ++i) {
      if (t <= durations_[i]) {
        const double total = durations_[i];
        const double ramp = ramps_[i];
        const double d = points_[i + 1] - points_[i];
        // Fraction of the leg covered with a trapezoidal speed profile.
        const double cruise = total - 2.0 * ramp;
        const double vmax = 1.0 / (cruise + ramp);  // normalised: area = 1
        double s = 0.0;
        if (ramp <= 0.0) {
          s = t / total;
        } else if (t < ramp) {
          s = 0.5 * vmax * t * t / ramp;
        } else if (t < ramp + cruise) {
          s = 0.5 * vmax * ramp + vmax * (t - ramp);
        } else {
          const double tr = total - t;
          s = 1.0 - 0.5 * vmax * tr * tr / ramp;
        }
        return points_[i] + d * s;
      }
      t -= durations_[i];
    }
    return points_.back();
  }

 private:
  std::vector<double> points_;
  double speed_;
  double ramp_;
  std::vector<double> durations_;
  std::vector<double> ramps_;
};

int frame_count_for(double natural_s, double duration_s, double rate_hz) {
  if (!(rate_hz > 0.0)) throw std::invalid_argument("trajectory: rate must be > 0");
  const double d = duration_s > 0.0 ? duration_s : natural_s;
  return std::max(1, static_cast<int>(std::lround(d * rate_hz)));
}

}  // namespace

Trajectory straight_move(Axis axis, double speed_mps, double rate_hz, double duration_s,
                         const Test2Geometry& g) {
  std::vector<double> points;
  if (axis == Axis::X) {
    points = {g.x_far_m, g.x_near_m, g.x_far_m};
  } else {
    const double a = axis == Axis::Y ? g.y_amplitude_m : g.z_amplitude_m;
    points = {0.0, a, -a, 0.0};
  }
  const LegPath path(points, speed_mps, 0.25);
  Trajectory tr;
  tr.rate_hz = rate_hz;
  const int n = frame_count_for(path.duration(), duration_s, rate_hz);
  tr.samples.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    RelativePose& p = tr.samples[static_cast<std::size_t>(i)];
    p.t_s = i / rate_hz;
    const double s = path.at(p.t_s);
    // Probe frame (X fwd, Y right, Z down) -> camera (x = Y, y = Z, z = X).
    if (axis == Axis::X) {
      p.drogue_cam = Eigen::Vector3d(0.0, 0.0, s);
    } else if (axis == Axis::Y) {
      p.drogue_cam = Eigen::Vector3d(s, 0.0, g.yz_range_m);
    } else {
      p.drogue_cam = Eigen::Vector3d(0.0, s, g.yz_range_m);
    }
  }
  return tr;
}

Trajectory wave_motion(double pitch_amplitude_deg, double rate_hz, double duration_s,
                       const Test2Geometry& g) {
  Trajectory tr;
  tr.rate_hz = rate_hz;
  const double natural = g.wave_period_s * g.wave_cycles;
  const int n = frame_count_for(natural, duration_s, rate_hz);
  tr.samples.resize(static_cast<std::size_t>(n));
  const double w = 2.0 * M_PI / g.wave_period_s;
  for (int i = 0; i < n; ++i) {
    RelativePose& p = tr.samples[static_cast<std::size_t>(i)];
    p.t_s = i / rate_hz;
    const double s = std::sin(w * p.t_s);
    p.drogue_cam = Eigen::Vector3d(0.0, g.wave_amplitude_m * s, g.yz_range_m);
    // Pitch of the drogue: rotation about the horizontal (camera x) axis.
    p.R_cam_drogue =
        Eigen::AngleAxisd(pitch_amplitude_deg * kDegToRad * s, Eigen::Vector3d::UnitX())
            .toRotationMatrix();
  }
  return tr;
}

Trajectory spiral_motion(double rate_hz, double duration_s) {
  const ProbeGeometry probe;
  constexpr double kStart = 6.0;
  constexpr double kEnd = 2.0;
  constexpr double kSpeed = 0.3;
  // 0.85 m at 6 m: the first pass below the probe (t = 1.8 s, 5.5 m) hides
  // ~91 % of the drogue with its centre still in the image, the second (4.3 m)
  // ~77 %, the later ones less (the radius shrinks faster than the drogue's
  // image grows): the occlusion sweeps past the paper's 80 % limit once.
  constexpr double kRadiusStart = 0.85;
  constexpr double kRadiusEnd = 0.2;
  constexpr double kTurnHz = 0.25;
  // Starts above the probe axis so the first pass comes after the tracker
  // has settled (not in its first second).
  constexpr double kPhaseStart = -0.5 * M_PI;
  const double natural = (kStart - kEnd) / kSpeed + 1.0;
  Trajectory tr;
  tr.rate_hz = rate_hz;
  const int n = frame_count_for(natural, duration_s, rate_hz);
  tr.samples.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    RelativePose& p = tr.samples[static_cast<std::size_t>(i)];
    p.t_s = i / rate_hz;
    const double frac = std::min(1.0, p.t_s * kSpeed / (kStart - kEnd));
    const double range = kStart - (kStart - kEnd) * frac;
    const double radius = kRadiusStart + (kRadiusEnd - kRadiusStart) * frac;
    const double phase = kPhaseStart + 2.0 * M_PI * kTurnHz * p.t_s;
    // The probe circles the drogue's axis: the drogue circles the probe
    // axis in the camera frame, passing below it (behind the probe: the
    // probe hides it most at phase atan2(axis_y, axis_x) = 73 deg, where
    // the camera's line of sight to the drogue runs along the tube).
    p.drogue_cam = Eigen::Vector3d(probe.axis_x_m + radius * std::cos(phase),
                                   probe.axis_y_m + radius * std::sin(phase), range);
  }
  return tr;
}

void fit_duration(Trajectory& tr, double duration_s) {
  if (!(duration_s > 0.0) || tr.samples.empty()) return;
  const auto n = static_cast<std::size_t>(std::max(1L, std::lround(duration_s * tr.rate_hz)));
  const RelativePose last = tr.samples.back();
  tr.samples.resize(n, last);
  for (std::size_t i = 0; i < n; ++i) tr.samples[i].t_s = static_cast<double>(i) / tr.rate_hz;
}

}  // namespace aarvis::sim
