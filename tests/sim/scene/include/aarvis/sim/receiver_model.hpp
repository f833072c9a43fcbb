#pragma once
// Linearised 6-DOF rigid-body model of the receiver's motion relative to the
// tanker (paper sec. 3.1, linearised as in sec. 3.3 at V = 200 m/s, 8000 m).
//
// The tanker flies straight and level at V; the reference frame moves with
// it (X forward, Y right, Z down, origin at the drogue). States are
// perturbations from trimmed flight at V:
//   x, y, z     position of the receiver's centre of gravity (m)
//   u, v, w     body-axis velocity perturbations (m/s)
//   p, q, r     body rates (rad/s)
//   phi, theta, psi  Euler angles (rad)
// Inputs: elevator, aileron, rudder (rad), throttle (normalised, +-1).
// Disturbance: linear gust velocities (u_g, v_g, w_g) along the body axes,
// entering through the aerodynamic (airspeed-dependent) derivatives.
// The stability derivatives are those of a stability-augmented fighter of
// the F-16 class at this flight condition (values and reasoning in
// docs/simulator.md); the full nonlinear F-16 of the paper is not modelled.
#include <Eigen/Core>

namespace aarvis::sim {

namespace rx {  // state indices
inline constexpr int kX = 0, kY = 1, kZ = 2, kU = 3, kV = 4, kW = 5, kP = 6, kQ = 7, kR = 8,
                     kPhi = 9, kTheta = 10, kPsi = 11;
inline constexpr int kStates = 12, kInputs = 4, kGusts = 3;
inline constexpr int kElevator = 0, kAileron = 1, kRudder = 2, kThrottle = 3;
}  // namespace rx

using ReceiverState = Eigen::Matrix<double, rx::kStates, 1>;
using ReceiverInput = Eigen::Matrix<double, rx::kInputs, 1>;

struct ReceiverModel {
  Eigen::Matrix<double, rx::kStates, rx::kStates> A;
  Eigen::Matrix<double, rx::kStates, rx::kInputs> B;
  Eigen::Matrix<double, rx::kStates, rx::kGusts> E;
  ReceiverInput input_limit;  // symmetric actuator limits

  // The F-16-class receiver at V = 200 m/s, h = 8000 m.
  static ReceiverModel fighter() noexcept;
};

// Exact zero-order-hold discretisation of x' = A x + B u + E g over dt.
struct DiscreteReceiver {
  Eigen::Matrix<double, rx::kStates, rx::kStates> Ad;
  Eigen::Matrix<double, rx::kStates, rx::kInputs> Bd;
  Eigen::Matrix<double, rx::kStates, rx::kGusts> Ed;
  double dt_s = 0.0;
};
DiscreteReceiver discretise(const ReceiverModel& m, double dt_s);

}  // namespace aarvis::sim
