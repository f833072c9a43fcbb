#include "aarvis/sim/lqr.hpp"

#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

namespace aarvis::sim {

LqrResult lqr_discrete(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                       const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != B.cols() ||
      R.cols() != B.cols()) {
    throw std::invalid_argument("lqr_discrete: inconsistent matrix sizes");
  }
  // SDA: A0 = A, G0 = B R^-1 B', H0 = Q;
  //   W = I + G H; A' = A W^-1 A; G' = G + A W^-1 G A^T; H' = H + A^T H W^-1 A.
  Eigen::MatrixXd a = A;
  Eigen::MatrixXd g = B * R.ldlt().solve(B.transpose());
  Eigen::MatrixXd h = Q;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  LqrResult res;
  for (int it = 1; it <= 100; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> w(eye + g * h);
    const Eigen::MatrixXd w_a = w.solve(a);
    const Eigen::MatrixXd w_g = w.solve(g);
    const Eigen::MatrixXd h_next = h + a.transpose() * h * w_a;
    g = g + a * w_g * a.transpose();
    a = a * w_a;
    const double change = (h_next - h).norm() / std::max(1.0, h_next.norm());
    h = 0.5 * (h_next + h_next.transpose());
    res.iterations = it;
    if (change < 1e-13) {
      res.converged = true;
      break;
    }
  }
  res.P = h;
  res.K = (R + B.transpose() * h * B).ldlt().solve(B.transpose() * h * A);
  return res;
}

double closed_loop_spectral_radius(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const Eigen::MatrixXd& K) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A - B * K);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace aarvis::sim
