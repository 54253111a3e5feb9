// Pinocchio's analytical ABA derivatives (Carpentier & Mansard 2018) on the
// peer-benchmark chains of pinocchio_chain.cpp: N rigid links on spherical
// joints. For each N in {8, 16, 32} prints one line
//   N aba_ns derivatives_ns
// (medians over ROUNDS rounds of the time per call): `aba` and
// `computeABADerivatives(q, v, tau)`, which gives ∂q̈/∂q, ∂q̈/∂v and
// M⁻¹ = ∂q̈/∂τ. Usage: pinocchio_derivatives ROUNDS
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/multibody.hpp>

#include "chain.hpp"
#include "timing.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace pinocchio;

int main(int argc, char **argv) {
  int rounds = argc > 1 ? std::atoi(argv[1]) : 31;
  std::srand(7);
  for (int n : {8, 16, 32}) {
    Model model = chain(n);
    Data data(model);
    Eigen::VectorXd q = randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq));
    Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
    volatile double sink = 0;
    double forward = median_ns(rounds, [&] {
      aba(model, data, q, v, tau);
      sink = sink + data.ddq[0];
    });
    double derivatives = median_ns(rounds, [&] {
      computeABADerivatives(model, data, q, v, tau);
      sink = sink + data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0);
    });
    std::printf("%d %.3f %.3f\n", n, forward, derivatives);
  }
  return 0;
}
