// The cost of the second-order certificate (docs/methods.md §M8; target: ≤ 20 % of a
// cold-start `shoot` of the elastica): the global search on the elastica row, and the
// verdict on its best extremal alone; and the verdict on the rotation row's multi-arc extremal
// with the box. Run in one process and compare.
#include <benchmark/benchmark.h>

#include <cmath>

#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/search/global_search.h"

namespace {

using namespace nauplius::shooting;

ShootingProblem Elastica() {
  return ShootingProblem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
}

void BM_ElasticaColdStart(benchmark::State& state) {
  const ShootingProblem problem = Elastica();
  double energy = NAN;
  for (auto _ : state) {
    const GlobalSearchResult result = FindExtremals(problem, GlobalSearchOptions{});
    energy = result.extremals.empty() ? NAN : result.extremals.front().energy();
  }
  state.counters["energy"] = energy;
}
BENCHMARK(BM_ElasticaColdStart)->Iterations(5)->Unit(benchmark::kMillisecond);

// The verdict on the best extremal `options` finds for `problem`, timed alone.
void TimeSecondOrder(benchmark::State& state, const ShootingProblem& problem,
                     const GlobalSearchOptions& options) {
  const GlobalSearchResult found = FindExtremals(problem, options);
  if (found.extremals.empty()) {
    state.SkipWithError("the search found no extremal");
    return;
  }
  SecondOrder so;
  for (auto _ : state) so = AnalyzeSecondOrder(problem, found.extremals.front());
  state.counters["margin"] = so.margin.value_or(NAN);
  state.counters["local_min"] = so.verdict == SecondOrderVerdict::kLocalMin;
  state.counters["held_arcs"] = so.held_arcs;
}

void BM_ElasticaSecondOrder(benchmark::State& state) {
  TimeSecondOrder(state, Elastica(), GlobalSearchOptions{});
}
BENCHMARK(BM_ElasticaSecondOrder)->Iterations(5)->Unit(benchmark::kMillisecond);

// The same certificate on a multi-arc extremal (docs/methods.md (M8.7)): the rotation row with
// the box (six boundary arcs, legs held at both ends).
void BM_RotationWithTheBoxSecondOrder(benchmark::State& state) {
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  TimeSecondOrder(state, ShootingProblem{BoundaryConditions::Parse("phi(0)=0, phi(T)=pi")},
                  options);
}
BENCHMARK(BM_RotationWithTheBoxSecondOrder)->Iterations(5)->Unit(benchmark::kMillisecond);

}  // namespace
