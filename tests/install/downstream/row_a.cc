// Row (a) of docs/model.md §8 solved through the installed headers and libraries: the global
// search, verified; prints the energy and exits 0 only when it is converged and within 1e-5
// of the independent value 3.86826.
#include <cmath>
#include <cstdio>

#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/io/shoot_run.h"

int main() {
  nauplius::shooting::ProblemRequest request;
  request.bc = "x(T)=0.1, y(T)=0.1, stroke";
  const nauplius::shooting::ProblemSpec spec = nauplius::shooting::ResolveProblem(request);
  const auto run = nauplius::shooting::RunShoot(spec, {}, std::nullopt);
  const auto* best = run->report.best;
  if (!best || !best->converged()) return 1;
  std::printf("row a: energy %.10f\n", best->energy());
  return std::abs(best->energy() - 3.86826) < 1e-5 ? 0 : 1;
}
