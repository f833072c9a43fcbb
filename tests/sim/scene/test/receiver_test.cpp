// Receiver model, LQR and approaches: the closed loop is stable, the
// approach converges to contact in still air and stays in a stated envelope
// in light turbulence. (The moderate out-of-view spell: scenario_test.cpp.)
#include <cmath>

#include <Eigen/Eigenvalues>

#include "aarvis/sim/lqr.hpp"
#include "aarvis/sim/receiver_approach.hpp"
#include "aarvis/sim/scene_renderer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;

TEST_GROUP(Receiver){};

TEST(Receiver, OpenLoopModesAreAircraftLike) {
  // The stability-augmented airframe alone is stable apart from the
  // position/heading integrators and the (neutral) spiral/phugoid modes.
  const ReceiverModel m = ReceiverModel::fighter();
  const DiscreteReceiver d = discretise(m, 1.0 / 240.0);
  const Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(d.Ad));
  CHECK(es.eigenvalues().cwiseAbs().maxCoeff() < 1.0 + 1e-3);
}

TEST(Receiver, LqrStabilisesTheDiscreteModel) {
  const ReceiverModel m = ReceiverModel::fighter();
  const DiscreteReceiver d = discretise(m, 1.0 / 240.0);
  Eigen::MatrixXd q = Eigen::MatrixXd::Identity(rx::kStates, rx::kStates);
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(rx::kInputs, rx::kInputs);
  const LqrResult res = lqr_discrete(d.Ad, d.Bd, q, r);
  CHECK(res.converged);
  CHECK(closed_loop_spectral_radius(d.Ad, d.Bd, res.K) < 1.0);
  // The Riccati solution satisfies the DARE.
  const Eigen::MatrixXd a = d.Ad;
  const Eigen::MatrixXd b = d.Bd;
  const Eigen::MatrixXd& p = res.P;
  const Eigen::MatrixXd resid =
      a.transpose() * p * a - p -
      a.transpose() * p * b * (r + b.transpose() * p * b).inverse() * b.transpose() * p * a + q;
  CHECK(resid.norm() < 1e-6 * p.norm());
}

TEST(Receiver, CalmAirApproachConvergesToContact) {
  const ApproachRun run = fly_approach(ApproachConfig::calm(1), 30.0);
  CHECK(run.contact_time_s > 20.0);
  CHECK(run.contact_time_s < 60.0);
  const ApproachSample& last = run.samples.back();
  CHECK(last.contact);
  CHECK(last.tip_m.norm() < 0.03);
  // Starts 6 m behind the drogue.
  DOUBLES_EQUAL(-6.0, run.samples.front().tip_m.x(), 1e-9);
}

TEST(Receiver, LightTurbulenceStaysInTheEnvelope) {
  // Envelope (docs/simulator.md): after the 5 s capture of the initial
  // offset, the tip stays within 0.6 m of the reference laterally and
  // vertically, the attitude within 10 deg, and contact is reached.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const ApproachRun run = fly_approach(ApproachConfig::light(seed), 30.0);
    CHECK(run.contact_time_s > 0.0);
    double max_lat = 0.0;
    double max_att = 0.0;
    for (const ApproachSample& s : run.samples) {
      if (s.t_s < 5.0) continue;
      const Eigen::Vector3d e = s.tip_m - s.reference_m;
      max_lat = std::max({max_lat, std::fabs(e.y()), std::fabs(e.z())});
      max_att = std::max(max_att, s.euler_rad.cwiseAbs().maxCoeff());
    }
    CHECK(max_lat < 0.6);
    CHECK(max_lat > 0.01);  // the turbulence does move the receiver
    CHECK(max_att < 10.0 * M_PI / 180.0);
  }
}

TEST(Receiver, SameSeedSameFlight) {
  ApproachConfig cfg = ApproachConfig::light(4);
  cfg.max_duration_s = 8.0;
  const ApproachRun a = fly_approach(cfg, 60.0);
  const ApproachRun b = fly_approach(cfg, 60.0);
  cfg.seed = 5;
  const ApproachRun c = fly_approach(cfg, 60.0);
  LONGS_EQUAL(a.samples.size(), b.samples.size());
  bool same = true;
  bool differs = false;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    same = same && a.samples[i].tip_m == b.samples[i].tip_m;
    if (i < c.samples.size()) differs = differs || a.samples[i].tip_m != c.samples[i].tip_m;
  }
  CHECK(same);
  CHECK(differs);
}
