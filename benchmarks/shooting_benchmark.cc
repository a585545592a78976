// Elastica solve from a 1e-3 guess: the reference extremal's nodes, perturbed
// relatively by 1e-3 with a fixed seed, solved with the default options (K = 20, LM on Ceres,
// 2 threads), including the verification. Counters: LM iterations, segment integrations.
#include <benchmark/benchmark.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/solver/extremal.h"

namespace {

using namespace nauplius::shooting;

struct Reference {
  std::string bc;
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 10, 1>> states;
};

Reference LoadElastica() {
  std::ifstream in(std::string(NAUPLIUS_TEST_DATA_DIR) + "/reference/extremals.json");
  const auto doc = nlohmann::json::parse(in);
  Reference r;
  for (const auto& e : doc["extremals"]) {
    if (e["name"] != "elastica") continue;
    r.bc = e["bc"];
    for (const auto& node : e["nodes"]) {
      r.times.push_back(node[0]);
      Eigen::Matrix<double, 10, 1> z;
      for (int i = 0; i < 10; ++i) z[i] = node[i + 1];
      r.states.push_back(z);
    }
  }
  return r;
}

void BM_ElasticaFromPerturbedGuess(benchmark::State& state) {
  const Reference reference = LoadElastica();
  ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
  problem.segments = static_cast<int>(state.range(0));
  const Nodes exact = NodesFromTrajectory(problem, reference.times, reference.states, true);
  std::mt19937 rng(2026);
  std::normal_distribution<double> normal(0.0, 1.0);
  Nodes guess = exact;
  for (Eigen::Index k = 0; k < guess.cols(); ++k) {
    for (int i = 0; i < 10; ++i)
      guess(i, k) += 1e-3 * std::max(1.0, std::abs(guess(i, k))) * normal(rng);
  }
  Extremal extremal;
  for (auto _ : state) {
    extremal = SolveExtremal(problem, guess);
    benchmark::DoNotOptimize(extremal.nodes.data());
  }
  if (!extremal.converged()) state.SkipWithError("not converged");
  state.counters["iterations"] = extremal.solve.iterations;
  state.counters["integrations"] = double(extremal.solve.integrations);
  state.counters["solve_s"] = extremal.solve.seconds;
  state.counters["energy"] = extremal.energy();
}

BENCHMARK(BM_ElasticaFromPerturbedGuess)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
