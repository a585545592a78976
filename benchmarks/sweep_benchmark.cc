// A 100-point sweep: row (a)'s target x(T) from 0.02 to 0.3 by pseudo-arclength
// (branch following, no probes), time per point, against a cold-start `shoot` at every tenth
// swept value. Medians over the points of one run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/search/global_search.h"

namespace {

using namespace nauplius::shooting;
using Clock = std::chrono::steady_clock;

void BM_HundredPointSweep(benchmark::State& state) {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.02, y(T)=0.1, stroke")};
  const int equation = problem.bc.FindEquation("x(T)");
  const GlobalSearchResult start = FindExtremals(problem, GlobalSearchOptions{});
  ContinuationOptions options;
  options.from = 0.02;
  options.to = 0.3;
  options.steps = 100;
  std::vector<double> per_point;
  ContinuationResult result;
  for (auto _ : state) {
    std::vector<double> stamps;
    auto previous = Clock::now();
    options.progress = [&](int, double, double) {
      const auto now = Clock::now();
      stamps.push_back(std::chrono::duration<double>(now - previous).count());
      previous = now;
    };
    result = Continue(problem, equation, start.extremals.front().nodes, options);
    per_point = stamps;
  }
  std::sort(per_point.begin() + 1, per_point.end());
  const double sweep_median = per_point[per_point.size() / 2];
  // Cold shoots at every tenth swept value.
  std::vector<double> cold;
  for (std::size_t i = 5; i < result.points.size(); i += 10) {
    ShootingProblem at = problem;
    at.bc.SetValue(equation, result.points[i].value);
    const auto t0 = Clock::now();
    FindExtremals(at, GlobalSearchOptions{});
    cold.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(cold.begin(), cold.end());
  const double cold_median = cold[cold.size() / 2];
  state.counters["points"] = double(result.points.size());
  state.counters["per_point_ms"] = 1e3 * sweep_median;
  state.counters["cold_shoot_ms"] = 1e3 * cold_median;
  state.counters["ratio"] = cold_median / sweep_median;
  std::printf(
      "sweep: %zu points in %.2f s, median %.1f ms per point; cold shoot median %.1f ms (%.1fx)\n",
      result.points.size(), result.seconds, 1e3 * sweep_median, 1e3 * cold_median,
      cold_median / sweep_median);
}

BENCHMARK(BM_HundredPointSweep)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
