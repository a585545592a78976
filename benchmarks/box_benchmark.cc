// The leg box (docs/box.md B8, B9): the rotation row of docs/model.md §8 with the box from a
// cold start (target: ≤ 2 s wall on 2 cores, E ≤ 73.47), and the interior-point direct stage
// alone at N = 100 and 200 from the 2-lap loop it starts from, for the split of the time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/global_search.h"

namespace {

using namespace nauplius::shooting;
constexpr double kPi = std::numbers::pi;

ShootingProblem Rotation() {
  return ShootingProblem{BoundaryConditions::Parse("phi(0)=0, phi(T)=pi")};
}

void BM_RotationWithTheBoxColdStart(benchmark::State& state) {
  const ShootingProblem problem = Rotation();
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  double energy = 0.0;
  for (auto _ : state) {
    const GlobalSearchResult result = FindExtremals(problem, options);
    energy = result.extremals.empty() ? NAN : result.extremals.front().energy();
  }
  state.counters["energy"] = energy;
}
BENCHMARK(BM_RotationWithTheBoxColdStart)->Iterations(3)->Unit(benchmark::kSecond);

void BM_InteriorPointDirect(benchmark::State& state) {
  const ShootingProblem problem = Rotation();
  const int n = static_cast<int>(state.range(0));
  DirectOptions options;
  options.method = DirectMethod::kInteriorPoint;
  options.box = true;
  options.intervals = n;
  options.max_iterations = 1000;
  Eigen::MatrixXd loop(2, n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = 4 * kPi * k / n;  // two laps of radius 0.5 about the box centre
    loop(0, k) = kPi / 2 + 0.5 * std::cos(s);
    loop(1, k) = 3 * kPi / 2 + 0.5 * std::sin(s);
  }
  DirectSolution solution;
  for (auto _ : state) solution = SolveDirect(problem, loop, Eigen::Vector3d::Zero(), options);
  state.counters["energy"] = solution.energy;
  state.counters["iterations"] = solution.iterations;
}
BENCHMARK(BM_InteriorPointDirect)->Arg(100)->Arg(200)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
