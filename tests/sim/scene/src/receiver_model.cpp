#include "aarvis/sim/receiver_model.hpp"

#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

namespace aarvis::sim {

ReceiverModel ReceiverModel::fighter() noexcept {
  using namespace rx;
  constexpr double kV0 = 200.0;  // trim airspeed (m/s)
  constexpr double kG = 9.80665;
  // Longitudinal stability derivatives (body axes, per unit perturbation).
  constexpr double Xu = -0.015, Xw = 0.035, Zu = -0.10, Zw = -0.95;
  constexpr double Mu = 0.0, Mw = -0.025, Mq = -1.3;
  constexpr double Z_de = -22.0, M_de = -14.0, X_dt = 4.0;
  // Lateral-directional.
  constexpr double Yv = -0.16, Lv = -0.06, Lp = -3.2, Lr = 0.45;
  constexpr double Nv = 0.022, Np = -0.025, Nr = -0.42;
  constexpr double L_da = -16.0, N_da = -1.0, L_dr = 2.0, N_dr = -3.2, Y_dr = 3.0;

  ReceiverModel m;
  m.A.setZero();
  m.B.setZero();
  m.E.setZero();
  // Kinematics relative to the tanker (linearised about level flight).
  m.A(kX, kU) = 1.0;
  m.A(kY, kV) = 1.0;
  m.A(kY, kPsi) = kV0;
  m.A(kZ, kW) = 1.0;
  m.A(kZ, kTheta) = -kV0;
  m.A(kPhi, kP) = 1.0;
  m.A(kTheta, kQ) = 1.0;
  m.A(kPsi, kR) = 1.0;
  // Longitudinal dynamics.
  m.A(kU, kU) = Xu;
  m.A(kU, kW) = Xw;
  m.A(kU, kTheta) = -kG;
  m.A(kW, kU) = Zu;
  m.A(kW, kW) = Zw;
  m.A(kW, kQ) = kV0;
  m.A(kQ, kU) = Mu;
  m.A(kQ, kW) = Mw;
  m.A(kQ, kQ) = Mq;
  m.B(kW, kElevator) = Z_de;
  m.B(kQ, kElevator) = M_de;
  m.B(kU, kThrottle) = X_dt;
  // Lateral-directional dynamics.
  m.A(kV, kV) = Yv;
  m.A(kV, kPhi) = kG;
  m.A(kV, kR) = -kV0;
  m.A(kP, kV) = Lv;
  m.A(kP, kP) = Lp;
  m.A(kP, kR) = Lr;
  m.A(kR, kV) = Nv;
  m.A(kR, kP) = Np;
  m.A(kR, kR) = Nr;
  m.B(kV, kRudder) = Y_dr;
  m.B(kP, kAileron) = L_da;
  m.B(kP, kRudder) = L_dr;
  m.B(kR, kAileron) = N_da;
  m.B(kR, kRudder) = N_dr;
  // Gusts: aerodynamic forces depend on the air-relative velocity
  // (u - u_g, v - v_g, w - w_g), so each gust enters with minus the
  // derivative of its velocity.
  for (int s : {kU, kV, kW, kP, kQ, kR}) {
    m.E(s, 0) = -m.A(s, kU);
    m.E(s, 1) = -m.A(s, kV);
    m.E(s, 2) = -m.A(s, kW);
  }
  m.input_limit << 0.436, 0.375, 0.524, 1.0;  // 25, 21.5, 30 deg; full throttle range
  return m;
}

DiscreteReceiver discretise(const ReceiverModel& m, double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("discretise: dt must be > 0");
  constexpr int n = rx::kStates;
  constexpr int nu = rx::kInputs + rx::kGusts;
  Eigen::Matrix<double, n + nu, n + nu> big = Eigen::Matrix<double, n + nu, n + nu>::Zero();
  big.topLeftCorner<n, n>() = m.A;
  big.block<n, rx::kInputs>(0, n) = m.B;
  big.block<n, rx::kGusts>(0, n + rx::kInputs) = m.E;
  const Eigen::MatrixXd e = (Eigen::MatrixXd(big) * dt_s).exp();
  DiscreteReceiver d;
  d.Ad = e.topLeftCorner(n, n);
  d.Bd = e.block(0, n, n, rx::kInputs);
  d.Ed = e.block(0, n + rx::kInputs, n, rx::kGusts);
  d.dt_s = dt_s;
  return d;
}

}  // namespace aarvis::sim
