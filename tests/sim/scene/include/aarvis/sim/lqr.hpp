#pragma once
// Discrete-time LQR: the gain K minimising sum x'Qx + u'Ru for
// x[k+1] = A x[k] + B u[k], u = -K x. The Riccati equation is solved with
// the structure-preserving doubling algorithm (quadratic convergence).
#include <Eigen/Core>

namespace aarvis::sim {

struct LqrResult {
  Eigen::MatrixXd K;
  Eigen::MatrixXd P;  // Riccati solution
  int iterations = 0;
  bool converged = false;
};

LqrResult lqr_discrete(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                       const Eigen::MatrixXd& R);

// Largest eigenvalue modulus of A - B K (< 1: the closed loop is stable).
double closed_loop_spectral_radius(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const Eigen::MatrixXd& K);

}  // namespace aarvis::sim
