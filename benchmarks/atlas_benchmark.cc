// The atlas targets of docs/methods.md §M9 on `stroke, phi(T)=phi(0)` over [−1, 1]²: the time
// of an N×N atlas (default 20 and 41) on this machine, and its values against independent
// cold global searches at C random grid points (the atlas may be lower, never higher by more
// than 1e-8 relative).
//
//   atlas_benchmark [N ... ] [--checks C] [--seed S]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "nauplius/core/heap_reuse.h"
#include "nauplius/shooting/io/shoot_run.h"
#include "nauplius/shooting/search/atlas.h"

namespace {

using namespace nauplius::shooting;

struct Family {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.5, y(T)=0.5, phi(T)=phi(0), stroke")};
  AtlasAxis x, y;
};

Family MakeFamily(int n) {
  Family f;
  f.x = {"X", f.problem.bc.FindEquation("x(T)"), 0.0, 1.0, -1.0, 1.0, n};
  f.y = {"Y", f.problem.bc.FindEquation("y(T)"), 0.0, 1.0, -1.0, 1.0, n};
  return f;
}

GlobalSearchOptions SearchOptions() {
  GlobalSearchOptions search;
  search.extremal = ShootExtremalOptions(ShootSettings{}, false);
  return search;
}

}  // namespace

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();  // as the CLI does (core/heap_reuse.h)
  std::vector<int> sizes;
  int checks = 20;
  unsigned seed = 7;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--checks" && a + 1 < argc)
      checks = std::atoi(argv[++a]);
    else if (arg == "--seed" && a + 1 < argc)
      seed = unsigned(std::atoi(argv[++a]));
    else
      sizes.push_back(std::atoi(argv[a]));
  }
  if (sizes.empty()) sizes = {20, 41};
  double worst = -1.0;
  for (int n : sizes) {
    const Family f = MakeFamily(n);
    AtlasOptions options;
    options.search = SearchOptions();
    const auto started = std::chrono::steady_clock::now();
    const AtlasResult r = RunAtlas(f.problem, f.x, f.y, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    int solved = 0;
    for (const AtlasPoint& p : r.points) solved += p.solved;
    std::printf(
        "atlas %dx%d: %.1f s, %d/%zu converged, %d sites, %d tiles, %d searches, %d "
        "neighbour continuations, %d rounds, %d improvements (%s)\n",
        n, n, seconds, solved, r.points.size(), r.sites, r.tiles, r.searches, r.neighbour_solves,
        r.rounds, r.improvements, AtlasStatusName(r.status));
    std::mt19937 random(seed);
    std::uniform_int_distribution<int> pick(0, n * n - 1);
    for (int c = 0; c < checks; ++c) {
      const AtlasPoint& p = r.points[std::size_t(pick(random))];
      const GlobalSearchResult cold =
          FindExtremals(AtlasPointProblem(f.problem, f.x, f.y, p.i, p.j), SearchOptions());
      const double e = cold.extremals.empty() ? 0.0 : cold.extremals.front().energy();
      const double relative = e > 0.0 ? (p.extremal.energy() - e) / e : 0.0;
      worst = std::max(worst, relative);
      std::printf("  (%+.3f, %+.3f) atlas %.10f cold %.10f  (atlas - cold)/cold %+.2e%s\n", p.x,
                  p.y, p.extremal.energy(), e, relative, relative > 1e-8 ? "  HIGHER" : "");
    }
  }
  if (checks > 0) std::printf("worst (atlas - cold)/cold: %+.2e (target <= 1e-8)\n", worst);
  return 0;
}
