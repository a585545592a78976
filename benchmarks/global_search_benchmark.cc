// The global search on the elastica problem from a cold start with default options
// (target: E ≤ 45.2 in ≤ 0.3 s wall on 2 cores), for seeds 1..20: wall time per seed, and at
// the end the median over seeds and the fraction of seeds that reach E ≤ 45.2.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "nauplius/core/heap_reuse.h"
#include "nauplius/shooting/search/global_search.h"

namespace {

using namespace nauplius::shooting;

std::vector<double> wall_times, energies;

void BM_ElasticaColdStart(benchmark::State& state) {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  GlobalSearchOptions options;
  options.seed = static_cast<unsigned>(state.range(0));
  options.extremal.verification.require_box = true;
  double energy = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const GlobalSearchResult result = FindExtremals(problem, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    energy = result.extremals.empty() ? 1e300 : result.extremals.front().energy();
    wall_times.push_back(seconds);
    energies.push_back(energy);
    state.SetIterationTime(seconds);
  }
  state.counters["energy"] = energy;
  state.counters["reached"] = energy <= 45.2 ? 1 : 0;
}

BENCHMARK(BM_ElasticaColdStart)
    ->DenseRange(1, 20)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();  // as the CLI does (core/heap_reuse.h)
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  if (!wall_times.empty()) {
    std::vector<double> sorted = wall_times;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const long reached =
        std::count_if(energies.begin(), energies.end(), [](double e) { return e <= 45.2; });
    std::printf(
        "elastica cold start over %zu seeds: median wall %.3f s, max %.3f s, E <= 45.2 for "
        "%ld/%zu\n",
        wall_times.size(), median, sorted.back(), reached, wall_times.size());
  }
  benchmark::Shutdown();
  return 0;
}
