// Is the global search global? (benchmarks/README.md "search_quality").
//
// Random targets (fixed seed) in four boundary-condition families, each solved twice:
//   - nauplius' cold start (FindExtremals, default options, no box), timed;
//   - an independent direct multistart: 32 leg-motion guesses (loops around centres spread
//     over ψ = θ1 − θ2, two radii, one and two laps, both senses; for open legs also straight
//     and diagonal motions) solved by the direct transcription at N = 40, the best 4 distinct
//     refined at N = 400 (RK4 pose, exact-Hessian SQP). The lowest N = 400 energy is the
//     reference; references are cached in a JSON file (--reference) so that re-runs only
//     time the search.
// Reports per target both energies and the ratio, then the fraction of targets where
// nauplius ≤ reference × (1 + 1e-3), the misses, and the median and maximum cold time.
// Options: --targets N (per family, default 10), --seeds S (repeat the search with seeds
// 1..S and report the spread of the best energy), --reference FILE, --recompute,
// --only K (run target K only).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "nauplius/core/heap_reuse.h"
#include "nauplius/shooting/search/candidates.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/global_search.h"

namespace {

using namespace nauplius::shooting;
constexpr double kPi = std::numbers::pi;

struct Target {
  std::string family, bc;
  bool periodic_legs = true;
};

std::vector<Target> MakeTargets(int per_family) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> position(-0.8, 0.8), rotation(-1.5, 1.5);
  std::vector<Target> targets;
  for (int i = 0; i < per_family; ++i) {
    const double x = position(rng), y = position(rng);
    targets.push_back({"periodic phi, stroke",
                       fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(T)=phi(0), stroke", x, y)});
  }
  for (int i = 0; i < per_family; ++i) {
    const double x = position(rng), y = position(rng);
    targets.push_back({"free phi, stroke", fmt::format("x(T)={:.4f}, y(T)={:.4f}, stroke", x, y)});
  }
  for (int i = 0; i < per_family; ++i) {
    const double x = position(rng), y = position(rng);
    targets.push_back({"phi(0) fixed, open legs",
                       fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(0)=0", x, y), false});
  }
  for (int i = 0; i < per_family; ++i) {
    const double x = position(rng), y = position(rng), v = rotation(rng);
    targets.push_back(
        {"phi(0), phi(T) fixed, stroke",
         fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(0)=0, phi(T)={:.4f}, stroke", x, y, v)});
  }
  return targets;
}

// Leg-motion guesses for the reference multistart, independent of the search's candidates.
std::vector<Eigen::MatrixXd> ReferenceGuesses(const Target& target, int n) {
  std::vector<Eigen::MatrixXd> guesses;
  for (double psi : {-kPi, -kPi / 2, 0.0, kPi / 2}) {
    for (double radius : {0.6, 1.2}) {
      for (int laps : {1, 2}) {
        for (double sense : {1.0, -1.0}) {
          Eigen::MatrixXd theta(2, n + 1);
          const Eigen::Vector2d centre(1.5, 1.5 - psi);
          for (int k = 0; k <= n; ++k) {
            const double a = 2 * kPi * laps * k / n;
            Eigen::Vector2d point =
                centre + radius * Eigen::Vector2d(std::cos(a), sense * std::sin(a));
            if (!target.periodic_legs) point += Eigen::Vector2d(0.8, -0.5) * k / n;
            theta.col(k) = point;
          }
          guesses.push_back(theta);
        }
      }
    }
  }
  if (!target.periodic_legs) {
    // Open legs: straight motions from centres spread over ψ, in eight directions, two lengths.
    for (double psi : {-kPi, -kPi / 2, 0.0, kPi / 2}) {
      for (int direction = 0; direction < 8; ++direction) {
        for (double length : {1.0, 2.5}) {
          const double a = direction * kPi / 4;
          Eigen::MatrixXd theta(2, n + 1);
          for (int k = 0; k <= n; ++k) {
            theta.col(k) =
                Eigen::Vector2d(1.5, 1.5 - psi) +
                length * (double(k) / n - 0.5) * Eigen::Vector2d(std::cos(a), std::sin(a));
          }
          guesses.push_back(theta);
        }
      }
    }
  }
  return guesses;
}

// The best reference path of the last ReferenceEnergy call (for --dump).
DirectSolution last_best;

double ReferenceEnergy(const Target& target) {
  ShootingProblem problem{BoundaryConditions::Parse(target.bc)};
  DirectOptions coarse{40};
  coarse.max_iterations = 60;
  std::vector<DirectSolution> solutions;
  for (const Eigen::MatrixXd& guess : ReferenceGuesses(target, 40)) {
    DirectSolution s = SolveDirect(problem, guess, Eigen::Vector3d::Zero(), coarse);
    if (s.feasible) solutions.push_back(std::move(s));
  }
  std::sort(solutions.begin(), solutions.end(),
            [](const DirectSolution& a, const DirectSolution& b) { return a.energy < b.energy; });
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> refined_from;
  DirectOptions fine{400};
  fine.max_iterations = 60;
  for (const DirectSolution& s : solutions) {
    if (refined_from.size() >= 4) break;
    if (std::any_of(refined_from.begin(), refined_from.end(),
                    [&](double e) { return std::abs(e - s.energy) < 1e-3 * e; })) {
      continue;
    }
    refined_from.push_back(s.energy);
    const DirectSolution r =
        SolveDirect(problem, ResampleLegPath(s.q.bottomRows(2), 400), s.q.col(0).head<3>(), fine);
    if (r.feasible && r.optimality < 1e-4 && r.energy < best) {
      best = r.energy;
      last_best = r;
    }
  }
  return best;
}

struct Run {
  double energy = std::numeric_limits<double>::infinity();
  double seconds = 0.0;
};

bool trace = false;

Run ColdStart(const Target& target, unsigned seed) {
  ShootingProblem problem{BoundaryConditions::Parse(target.bc)};
  GlobalSearchOptions options;
  options.seed = seed;
  if (trace) options.trace = [](const std::string& line) { std::printf("    %s\n", line.c_str()); };
  const auto start = std::chrono::steady_clock::now();
  const GlobalSearchResult result = FindExtremals(problem, options);
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.extremals.empty()) run.energy = result.extremals.front().energy();
  return run;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();  // as the CLI does (core/heap_reuse.h)
  int per_family = 10, seeds = 1, only = -1;
  bool recompute = false;
  std::string dump;  // with --only: write the reference path as CSV (t,x,y,phi,theta1,theta2)
  std::string reference_path = "benchmarks/data/search_reference.json";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--targets" && i + 1 < argc)
      per_family = std::atoi(argv[++i]);
    else if (arg == "--seeds" && i + 1 < argc)
      seeds = std::atoi(argv[++i]);
    else if (arg == "--only" && i + 1 < argc)
      only = std::atoi(argv[++i]);
    else if (arg == "--reference" && i + 1 < argc)
      reference_path = argv[++i];
    else if (arg == "--recompute")
      recompute = true;
    else if (arg == "--trace")
      trace = true;
    else if (arg == "--dump" && i + 1 < argc)
      dump = argv[++i];
  }
  nlohmann::json cache = nlohmann::json::object();
  if (std::ifstream in(reference_path); in && !recompute) in >> cache;
  const std::vector<Target> targets = MakeTargets(per_family);
  int within = 0, compared = 0;
  std::vector<double> times;
  std::vector<std::string> misses;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (only >= 0 && static_cast<int>(t) != only) continue;
    const Target& target = targets[t];
    if (!dump.empty()) {
      ReferenceEnergy(target);
      std::ofstream out(dump);
      out.precision(17);
      out << "t,x,y,phi,theta1,theta2\n";
      for (Eigen::Index k = 0; k < last_best.q.cols(); ++k) {
        out << last_best.times[k];
        for (int c = 0; c < 5; ++c) out << ',' << last_best.q(c, k);
        out << '\n';
      }
    }
    if (!cache.contains(target.bc)) {
      const double energy = ReferenceEnergy(target);
      cache[target.bc] = std::isfinite(energy) ? nlohmann::json(energy) : nlohmann::json();
      std::ofstream(reference_path) << cache.dump(1) << '\n';
    }
    // JSON has no infinity: a multistart that found nothing is stored as null.
    const double reference = cache[target.bc].is_number() ? cache[target.bc].get<double>()
                                                          : std::numeric_limits<double>::infinity();
    double lowest = std::numeric_limits<double>::infinity(), highest = 0.0;
    double first_time = 0.0;
    for (int s = 1; s <= seeds; ++s) {
      const Run run = ColdStart(target, static_cast<unsigned>(s));
      if (s == 1) first_time = run.seconds;
      times.push_back(run.seconds);
      lowest = std::min(lowest, run.energy);
      highest = std::max(highest, run.energy);
    }
    const Run first{highest, first_time};
    const bool ok = highest <= reference * (1 + 1e-3);
    ++compared;
    within += ok;
    std::printf("%2zu %-32s %-60s ref %10.5f  nauplius %10.5f%s  ratio %.5f  %.2f s %s\n", t,
                target.family.c_str(), target.bc.c_str(), reference, highest,
                seeds > 1 ? fmt::format(" (seeds: {:.5f}..{:.5f})", lowest, highest).c_str() : "",
                highest / reference, first.seconds, ok ? "" : "MISS");
    if (!ok)
      misses.push_back(
          fmt::format("{}: reference {:.6f}, nauplius {:.6f}", target.bc, reference, highest));
    std::fflush(stdout);
  }
  std::printf(
      "\n%d/%d targets within 1e-3 of the direct multistart (or lower); median cold time %.3f s, "
      "max %.3f s\n",
      within, compared, Median(times),
      times.empty() ? 0.0 : *std::max_element(times.begin(), times.end()));
  for (const auto& m : misses) std::printf("miss: %s\n", m.c_str());
  return 0;
}
