#pragma once
// Trajectories of the drogue relative to the camera, sampled at frame times.
//
// The paper's Test 2 motions (sec. 5.1.2), with the drogue stationary and
// the probe (camera) moving, or the drogue moving in front of a fixed camera,
// which is the same relative motion:
//  - straight moves along one axis at 400, 1000 or 2000 mm/s;
//  - a "wave": sinusoidal vertical translation with a pitch of the drogue of
//    +-5, +-10 or +-20 deg;
//  - a spiral of the probe in the transverse plane during a steady approach,
//    which brings the drogue behind the probe.
// The receiver approaches in turbulence are in receiver_approach.hpp.
#include <string>
#include <vector>

#include "aarvis/sim/relative_pose.hpp"

namespace aarvis::sim {

struct Trajectory {
  double rate_hz = 30.0;
  std::vector<RelativePose> samples;  // one per frame, t = i / rate_hz
};

enum class Axis : int { X = 0, Y = 1, Z = 2 };  // probe frame: X forward, Y right, Z down

// Where the straight moves and the wave happen (range to the drogue, m).
struct Test2Geometry {
  double x_near_m = 2.0;  // X moves: from x_far to x_near and back
  double x_far_m = 6.5;
  double yz_range_m = 4.0;     // Y/Z moves and wave happen at this range
  double y_amplitude_m = 0.9;  // the drogue reaches the image edge
  double z_amplitude_m = 0.7;
  double wave_amplitude_m = 0.35;
  double wave_period_s = 4.0;
  int wave_cycles = 3;
};

// Straight move along `axis` at `speed_mps`: out and back (X) or centre ->
// +A -> -A -> centre (Y, Z), constant speed with 0.25 s accelerations.
// duration_s > 0 truncates or holds the last pose.
Trajectory straight_move(Axis axis, double speed_mps, double rate_hz, double duration_s = 0.0,
                         const Test2Geometry& g = Test2Geometry{});

// Wave: vertical translation A sin(wt) and drogue pitch amp sin(wt).
Trajectory wave_motion(double pitch_amplitude_deg, double rate_hz, double duration_s = 0.0,
                       const Test2Geometry& g = Test2Geometry{});

// Spiral: approach from 6 m to 2 m at 0.3 m/s with the probe circling the
// drogue axis (radius shrinking 0.85 -> 0.2 m, 0.25 Hz, starting above the
// probe axis) so the drogue passes behind the probe: ~91 % occluded at the
// first pass (5.5 m, centre in the image), ~77 % at the second, less later.
Trajectory spiral_motion(double rate_hz, double duration_s = 0.0);

// Resamples/extends to a duration: truncates, or repeats the last pose.
void fit_duration(Trajectory& tr, double duration_s);

}  // namespace aarvis::sim
