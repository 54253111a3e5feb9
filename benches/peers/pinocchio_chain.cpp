// Pinocchio on the peer-benchmark chain (benches/peers/README.md): N rigid
// links on spherical joints, each of mass 1 and length 1 along x, centre
// of mass (0.5, 0, 0), inertia about it diag(0.01, 1/12, 1/12), gravity
// -9.81 z. The same chain as flexloop's `chain_N` mechanisms.
//
// Usage: pinocchio_chain ROUNDS STATES_FILE
// For each N in {8, 16, 32, 64} prints one line
//   N aba_local_ns aba_world_ns dense_ns
// (medians over ROUNDS rounds of the time per call), and writes to
// STATES_FILE, per N, one random state in flexloop's layout and the
// accelerations Pinocchio gives there: lines "N", "q …" (quaternions
// [w, x, y, z] per joint), "u …" (each link's absolute angular velocity in
// its own axes, data.v[i].angular), "udot …" (data.a[i].angular after
// forwardKinematics(q, v, aba(q, v, 0))) and "udot_world …" (the same with
// aba's WORLD convention).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include "chain.hpp"
#include "timing.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pinocchio;

int main(int argc, char **argv) {
  int rounds = argc > 1 ? std::atoi(argv[1]) : 31;
  FILE *states = std::fopen(argc > 2 ? argv[2] : "pinocchio_states.txt", "w");
  std::srand(7);
  for (int n : {8, 16, 32, 64}) {
    Model model = chain(n);
    Data data(model);
    Eigen::VectorXd q = randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq));
    Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
    volatile double sink = 0;
    double local = median_ns(rounds, [&] {
      aba(model, data, q, v, tau, Convention::LOCAL);
      sink = sink + data.ddq[0];
    });
    double world = median_ns(rounds, [&] {
      aba(model, data, q, v, tau, Convention::WORLD);
      sink = sink + data.ddq[0];
    });
    double dense = dense_ns(rounds, model, data, q, v, tau);
    std::printf("%d %.3f %.3f %.3f\n", n, local, world, dense);
    // The accuracy state, in flexloop's layout: accelerations of both
    // conventions.
    Eigen::VectorXd a_world = aba(model, data, q, v, tau, Convention::WORLD);
    Eigen::VectorXd a = aba(model, data, q, v, tau, Convention::LOCAL);
    forwardKinematics(model, data, q, v, a_world);
    std::vector<double> world_angular;
    for (int i = 1; i <= n; ++i)
      for (int k = 0; k < 3; ++k) world_angular.push_back(data.a[i].angular()[k]);
    forwardKinematics(model, data, q, v, a);
    std::fprintf(states, "%d\nq", n);
    for (int i = 0; i < n; ++i)
      std::fprintf(states, " %.17g %.17g %.17g %.17g", q[4 * i + 3], q[4 * i], q[4 * i + 1], q[4 * i + 2]);
    std::fprintf(states, "\nu");
    for (int i = 1; i <= n; ++i)
      for (int k = 0; k < 3; ++k) std::fprintf(states, " %.17g", data.v[i].angular()[k]);
    std::fprintf(states, "\nudot");
    for (int i = 1; i <= n; ++i)
      for (int k = 0; k < 3; ++k) std::fprintf(states, " %.17g", data.a[i].angular()[k]);
    std::fprintf(states, "\nudot_world");
    for (double x : world_angular) std::fprintf(states, " %.17g", x);
    std::fprintf(states, "\n");
  }
  std::fclose(states);
  return 0;
}
