// M(q) + bias C(q,v)v + G(q) + world-aligned point Jacobian J(q) + J̇q̇ of the Panda (fingers
// locked) with Pinocchio's C++ library, at the configurations of a text file written by
// scripts/bench_vs_pinocchio.sh from crates/pathfollow/tests/data/pinocchio_panda.json
// (the same ones crates/pathfollow/benches/urdf.rs times). Prints the time per
// configuration (median of the rounds) in ns.
//
// usage: bench <model.txt> <configs.txt> [rounds]
// model.txt: the reduced Panda model with its "output_point" frame, as Pinocchio builds it
// from robots/panda.urdf (scripts/pinocchio_reference.py --save-model, Model::saveToText);
// configs.txt: "count nq", then count pairs of lines q (nq values) and v (nq values).

#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace pin = pinocchio;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench <model.txt> <configs.txt> [rounds]\n";
    return 2;
  }
  const int rounds = argc > 3 ? std::stoi(argv[3]) : 15;
  pin::Model model;
  model.loadFromText(argv[1]);
  const auto point = model.getFrameId("output_point");
  std::ifstream in(argv[2]);
  int count = 0, nq = 0;
  in >> count >> nq;
  if (model.nq != nq || point >= model.frames.size()) {
    std::cerr << "model mismatch: nq " << model.nq << " vs " << nq << "\n";
    return 1;
  }
  std::vector<Eigen::VectorXd> qs(count, Eigen::VectorXd(nq)), vs(count, Eigen::VectorXd(nq));
  for (int c = 0; c < count; ++c) {
    for (int i = 0; i < nq; ++i) in >> qs[c][i];
    for (int i = 0; i < nq; ++i) in >> vs[c][i];
  }
  pin::Data data(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
  pin::Data::Matrix6x jac = pin::Data::Matrix6x::Zero(6, model.nv);
  double checksum = 0.0;
  auto evaluate = [&](int c) {
    const auto& q = qs[c];
    const auto& v = vs[c];
    // Kinematics with q̈ = 0, then the Jacobians from those placements.
    pin::forwardKinematics(model, data, q, v, zero);
    pin::updateFramePlacement(model, data, point);
    pin::computeJointJacobians(model, data);
    pin::getFrameJacobian(model, data, point, pin::LOCAL_WORLD_ALIGNED, jac);
    const auto acc = pin::getFrameClassicalAcceleration(model, data, point, pin::LOCAL_WORLD_ALIGNED);
    pin::rnea(model, data, q, v, zero);
    pin::crba(model, data, q);
    checksum += acc.linear()[0] + jac(0, 0) + data.tau[0] + data.M(0, model.nv - 1);
  };
  // Warm up, then time rounds of many passes over the configurations.
  for (int r = 0; r < 2000; ++r) evaluate(r % count);
  const int passes = 20000 / count + 1;
  std::vector<double> per_config;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int p = 0; p < passes; ++p)
      for (int c = 0; c < count; ++c) evaluate(c);
    const auto t1 = std::chrono::steady_clock::now();
    per_config.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / (passes * count));
  }
  std::sort(per_config.begin(), per_config.end());
  std::printf("pinocchio %s: M+bias+J+Jdqd per configuration: median %.1f ns, min %.1f ns (%d configurations, checksum %g)\n",
              PINOCCHIO_VERSION, per_config[per_config.size() / 2], per_config.front(), count, checksum);
  return 0;
}
