// Pinocchio on the peer benchmark's robots (benches/peers/README.md): the
// URDF files of mechanisms/urdf/, as Pinocchio's parser models them.
//
// Usage: pinocchio_urdf ROUNDS NAME MODEL [NAME MODEL …]
// MODEL is the text urdf_model.py writes: the joints and bodies of
// Pinocchio's model of the URDF (rebuilt here with the header-only API, so
// this program does not depend on the flags the compiled parser library
// was built with) and one state (the first of
// mechanisms/urdf/pinocchio_aba.json, which flexloop's `robots` bench
// times too). For each robot prints one line
//   NAME aba_local_ns dense_ns
// (medians over ROUNDS rounds of the time per call; dense: crba + nle + a
// Cholesky solve).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include "timing.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace pinocchio;

static std::vector<double> numbers(std::istringstream &words) {
  std::vector<double> xs;
  for (double x; words >> x;) xs.push_back(x);
  return xs;
}

static Eigen::VectorXd vector(const std::vector<double> &xs) {
  return Eigen::Map<const Eigen::VectorXd>(xs.data(), xs.size());
}

// The model and state of urdf_model.py's text.
static bool read(const char *file, Model &model, Eigen::VectorXd &q, Eigen::VectorXd &v, Eigen::VectorXd &tau,
                 Eigen::VectorXd &ddq, Eigen::VectorXd &damping) {
  std::ifstream in(file);
  std::string line;
  std::vector<JointIndex> joints;
  std::size_t body = 0;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag == "joint") {
      int parent;
      std::string kind;
      words >> parent >> kind;
      std::vector<double> x = numbers(words);
      if (x.size() != 15) return false;
      Eigen::Vector3d axis(x[0], x[1], x[2]);
      Eigen::Matrix3d r;
      r << x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11];
      SE3 placement(r, Eigen::Vector3d(x[12], x[13], x[14]));
      std::string name = "j" + std::to_string(joints.size() + 1);
      JointIndex j;
      if (kind == "RX") j = model.addJoint(parent, JointModelRX(), placement, name);
      else if (kind == "RY") j = model.addJoint(parent, JointModelRY(), placement, name);
      else if (kind == "RZ") j = model.addJoint(parent, JointModelRZ(), placement, name);
      else if (kind == "RU") j = model.addJoint(parent, JointModelRevoluteUnaligned(axis), placement, name);
      else if (kind == "PX") j = model.addJoint(parent, JointModelPX(), placement, name);
      else if (kind == "PY") j = model.addJoint(parent, JointModelPY(), placement, name);
      else if (kind == "PZ") j = model.addJoint(parent, JointModelPZ(), placement, name);
      else if (kind == "PU") j = model.addJoint(parent, JointModelPrismaticUnaligned(axis), placement, name);
      else return false;
      joints.push_back(j);
    } else if (tag == "body") {
      std::vector<double> x = numbers(words);
      if (x.size() != 10 || body >= joints.size()) return false;
      Eigen::Matrix3d inertia;
      inertia << x[4], x[5], x[6], x[5], x[7], x[8], x[6], x[8], x[9];
      model.appendBodyToJoint(joints[body++], Inertia(x[0], Eigen::Vector3d(x[1], x[2], x[3]), inertia), SE3::Identity());
    } else if (tag == "q") {
      q = vector(numbers(words));
    } else if (tag == "v") {
      v = vector(numbers(words));
    } else if (tag == "tau") {
      tau = vector(numbers(words));
    } else if (tag == "ddq") {
      ddq = vector(numbers(words));
    } else if (tag == "damping") {
      damping = vector(numbers(words));
    }
  }
  model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  return body == joints.size() && q.size() == model.nq && v.size() == model.nv && tau.size() == model.nv &&
         ddq.size() == model.nv && damping.size() == model.nv;
}

int main(int argc, char **argv) {
  int rounds = argc > 1 ? std::atoi(argv[1]) : 31;
  for (int a = 2; a + 1 < argc; a += 2) {
    Model model;
    Eigen::VectorXd q, v, tau, expected, damping;
    if (!read(argv[a + 1], model, q, v, tau, expected, damping)) {
      std::fprintf(stderr, "%s: cannot read the model %s\n", argv[a], argv[a + 1]);
      return 1;
    }
    Data data(model);
    // The rebuilt model is the URDF's: its accelerations at the state.
    Eigen::VectorXd check = aba(model, data, q, v, tau - damping.cwiseProduct(v), Convention::LOCAL);
    double error = (check - expected).lpNorm<Eigen::Infinity>() / std::max(1.0, expected.lpNorm<Eigen::Infinity>());
    if (!(error < 1e-12)) {
      std::fprintf(stderr, "%s: the rebuilt model differs from the URDF's by %g\n", argv[a], error);
      return 1;
    }
    volatile double sink = 0;
    double local = median_ns(rounds, [&] {
      aba(model, data, q, v, tau, Convention::LOCAL);
      sink = sink + data.ddq[0];
    });
    double dense = dense_ns(rounds, model, data, q, v, tau);
    std::printf("%s %.3f %.3f\n", argv[a], local, dense);
  }
  return 0;
}
