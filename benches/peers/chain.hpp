// The peer-benchmark chain shared by the Pinocchio programs: N rigid links
// on spherical joints, each of mass 1 and length 1 along x, centre of mass
// (0.5, 0, 0), inertia about it diag(0.01, 1/12, 1/12), gravity -9.81 z
// (flexloop's `chain_N` mechanisms, benches/build.rs).
#pragma once

#include <pinocchio/multibody.hpp>

#include <string>

using namespace pinocchio;

static Model chain(int n) {
  Model m;
  m.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  JointIndex parent = 0;
  for (int i = 0; i < n; ++i) {
    SE3 placement = SE3::Identity();
    if (i > 0) placement.translation() = Eigen::Vector3d(1, 0, 0);
    JointIndex j = m.addJoint(parent, JointModelSpherical(), placement, "j" + std::to_string(i));
    Eigen::Matrix3d inertia = Eigen::Vector3d(0.01, 1.0 / 12.0, 1.0 / 12.0).asDiagonal();
    m.appendBodyToJoint(j, Inertia(1.0, Eigen::Vector3d(0.5, 0, 0), inertia), SE3::Identity());
    parent = j;
  }
  return m;
}
