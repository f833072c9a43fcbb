#pragma once
// A receiver flying a probe-and-drogue approach (paper sec. 3.3): the
// linearised 6-DOF receiver (receiver_model.hpp) in Dryden turbulence
// (dryden.hpp) under an LQR state-feedback controller that follows a series
// of approach waypoints for the probe tip. The reference point slews toward
// the active waypoint at the waypoint's speed; the switching logic activates
// the next waypoint once the reference has arrived, the tip is within the
// waypoint's tolerance and its dwell time has passed. The last waypoint is
// the drogue (contact).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aarvis/sim/dryden.hpp"
#include "aarvis/sim/probe_geometry.hpp"
#include "aarvis/sim/receiver_model.hpp"
#include "aarvis/sim/trajectory.hpp"

namespace aarvis::sim {

struct Waypoint {
  Eigen::Vector3d tip_m;  // probe tip relative to the drogue, tanker frame (X fwd, Y right, Z down)
  double speed_mps;       // reference slew speed toward it
  double tolerance_m;     // tip within this of the waypoint counts as reached
  double dwell_s;         // time to hold once reached, then switch
};

struct ApproachConfig {
  DrydenParams turbulence = DrydenParams::light();
  std::vector<Waypoint> waypoints;
  Eigen::Vector3d start_tip_m = Eigen::Vector3d(-6.0, 0.4, 0.3);
  // Camera on the probe base, relative to the centre of gravity (body axes).
  Eigen::Vector3d camera_from_cg_m = Eigen::Vector3d(7.0, 0.8, -0.4);
  ProbeGeometry probe;
  double max_duration_s = 120.0;  // stop here even without contact
  double hold_after_contact_s = 2.0;
  std::uint64_t seed = 1;
  std::string description;

  // 6 m pre-contact approach, hold, close to contact (light turbulence).
  static ApproachConfig light(std::uint64_t seed);
  // The same in moderate turbulence, with a break-away below the drogue
  // during which the drogue leaves the field of view for a few seconds.
  static ApproachConfig moderate(std::uint64_t seed);
  // The light approach in still air (tests).
  static ApproachConfig calm(std::uint64_t seed);
};

struct ApproachSample {
  double t_s = 0.0;
  Eigen::Vector3d tip_m = Eigen::Vector3d::Zero();        // tip relative to drogue, tanker frame
  Eigen::Vector3d reference_m = Eigen::Vector3d::Zero();  // reference tip position
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();    // roll, pitch, yaw of the receiver
  Eigen::Vector3d gust_mps = Eigen::Vector3d::Zero();
  ReceiverInput input = ReceiverInput::Zero();
  int waypoint = 0;
  bool contact = false;  // last waypoint reached
};

struct ApproachRun {
  std::vector<ApproachSample> samples;  // at the camera rate
  double contact_time_s = -1.0;         // first time the last waypoint was reached; -1 never
};

// Flies the approach; samples at rate_hz (the dynamics run at 240 Hz for
// 30 and 60 Hz cameras: rate_hz must divide 240 or the step is adjusted).
ApproachRun fly_approach(const ApproachConfig& cfg, double rate_hz);

// The drogue relative to the camera for each approach sample.
Trajectory approach_trajectory(const ApproachConfig& cfg, const ApproachRun& run, double rate_hz);

}  // namespace aarvis::sim
