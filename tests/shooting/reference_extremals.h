// The independent reference extremals (tests/data/reference/extremals.json) as node lists,
// and seeded perturbations of node guesses.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"
#include "tests/core/test_reference.h"

namespace nauplius::testing {

struct ReferenceExtremal {
  std::string name, bc;
  double energy = 0.0;
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 10, 1>> states;
};

inline std::vector<ReferenceExtremal> LoadReferenceExtremals() {
  const nlohmann::json doc = LoadReference("extremals.json");
  std::vector<ReferenceExtremal> list;
  for (const auto& e : doc["extremals"]) {
    ReferenceExtremal r;
    r.name = e["name"];
    r.bc = e["bc"];
    r.energy = e["energy"];
    for (const auto& node : e["nodes"]) {
      const Eigen::VectorXd v = ToVector(node);
      r.times.push_back(v[0]);
      r.states.push_back(v.tail(10));
    }
    list.push_back(std::move(r));
  }
  return list;
}

inline ReferenceExtremal FindReference(const std::string& name) {
  for (auto& r : LoadReferenceExtremals()) {
    if (r.name == name) return r;
  }
  throw std::runtime_error("no reference extremal " + name);
}

// Relative perturbation of every node value: z ↦ z + size·max(1, |z|)·N(0, 1).
inline void Perturb(shooting::Nodes& nodes, double size, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
    for (int i = 0; i < 10; ++i)
      nodes(i, k) += size * std::max(1.0, std::abs(nodes(i, k))) * normal(rng);
  }
}

}  // namespace nauplius::testing
