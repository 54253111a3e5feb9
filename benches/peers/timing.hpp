// Timing shared by the peer benchmark's Pinocchio programs.
#pragma once

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <vector>

// Median nanoseconds per call of f over `rounds` rounds of batches long
// enough to take ~2 ms each.
template <typename F> static double median_ns(int rounds, F f) {
  using clock = std::chrono::steady_clock;
  int batch = 1;
  for (;;) {
    auto t0 = clock::now();
    for (int k = 0; k < batch; ++k) f();
    double dt = std::chrono::duration<double>(clock::now() - t0).count();
    if (dt > 2e-3) break;
    batch *= 2;
  }
  std::vector<double> t;
  for (int r = 0; r < rounds; ++r) {
    auto t0 = clock::now();
    for (int k = 0; k < batch; ++k) f();
    t.push_back(std::chrono::duration<double>(clock::now() - t0).count() * 1e9 / batch);
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

// Median nanoseconds per call of the standard dense route: M by CRBA, bias
// by RNEA, a Cholesky solve.
static double dense_ns(int rounds, const pinocchio::Model &model, pinocchio::Data &data, const Eigen::VectorXd &q,
                       const Eigen::VectorXd &v, const Eigen::VectorXd &tau) {
  volatile double sink = 0;
  Eigen::VectorXd ddq(model.nv);
  return median_ns(rounds, [&] {
    pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    pinocchio::nonLinearEffects(model, data, q, v);
    ddq = data.M.llt().solve(tau - data.nle);
    sink = sink + ddq[0];
  });
}
