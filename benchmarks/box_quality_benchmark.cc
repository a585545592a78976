// Is the box search global? (benchmarks/README.md, "box_quality").
//
// Random box-active targets (drawn by --seed) in seven boundary-condition families, each solved
// twice:
//   - nauplius' cold start with the leg box (`nauplius shoot --bc ... --box` with its defaults,
//     second-order verdicts included), timed;
//   - an independent reference: Ipopt multistart on the peers' trapezoidal transcription with
//     controls constant per interval (benchmarks/peers/trapezoidal_nlp.h, the box as bounds) from
//     36 leg-motion guesses (loops about the box centre of 1–3 laps in both senses and two radii,
//     tilted ellipses, loops about the centroids of the two triangles θ2 ≷ θ1 + π and about points
//     near the corners; for open legs also straight sweeps), N = 200, the three lowest distinct
//     solutions refined to N = 400. The lowest N = 400 energy is the reference; a target counts
//     only when that solution touches the box (a bound active with a positive multiplier).
//     References are cached in a JSON file (--reference) so that re-runs only time the search.
// Reports per target both energies and the excess E/E_ref − 1, then the fraction of targets with
// excess ≤ 0.2 % (the transcription's discretization error at N = 400 is below that), the worst
// excess, the median and maximum time, and which route of the box search found each best.
//
// Options: --seed S (targets; default 1), --targets N (per family, default 6), --reference FILE,
// --references-only (compute and cache the references, no search), --cached-only (skip targets
// without a cached reference), --shard K/M (targets with index ≡ K mod M only), --only I,
// --search-seed S (nauplius' --seed, default 1), --trace.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "benchmarks/peers/trapezoidal_nlp.h"
#include "nauplius/core/heap_reuse.h"
#include "nauplius/shooting/io/shoot_run.h"

namespace {

using namespace nauplius::shooting;
namespace peers = nauplius::peers;
constexpr double kPi = std::numbers::pi;
constexpr double kAtOrBelow = 2e-3;  // relative excess still counted as at or below
constexpr int kReferenceIntervals = 200, kRefinedIntervals = 400, kRefined = 3;

struct Target {
  std::string family, bc;
  bool periodic_legs = true;
  Eigen::Vector2d theta0 = Eigen::Vector2d(-1, -1);  // fixed start angles (< 0: free)
  double phi0 = 0.0;                                 // φ(0) guess
};

struct Draw {
  std::mt19937 rng;
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  double Signed(double lo, double hi) {
    const double magnitude = Uniform(lo, hi);
    return Uniform(0, 1) < 0.5 ? -magnitude : magnitude;
  }
  Eigen::Vector2d Displacement(double lo, double hi) {
    const double r = Uniform(lo, hi), a = Uniform(-kPi, kPi);
    return r * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
};

// One target of family f.
Target DrawTarget(int family, Draw& d) {
  Target t;
  switch (family) {
    case 0: {
      // Below |d| ≈ 1 the reference's lowest stroke with φ(T) = φ(0) mostly lies inside the
      // box (6 of 8 draws on [0.75, 1]).
      const Eigen::Vector2d p = d.Displacement(1.0, 1.4);
      t.family = "stroke, phi periodic";
      t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(T)=phi(0), stroke", p[0], p[1]);
      break;
    }
    case 1: {
      const Eigen::Vector2d p = d.Displacement(0.0, 0.5);
      t.family = "stroke, phi coupled";
      t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(T)=phi(0)+{:.4f}, stroke", p[0], p[1],
                         d.Signed(1.6, 2.8));
      break;
    }
    case 2: {
      const Eigen::Vector2d p = d.Displacement(0.5, 0.95);
      t.family = "stroke, phi(T) fixed";
      t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(T)={:.4f}, stroke", p[0], p[1],
                         d.Uniform(-kPi, kPi));
      break;
    }
    case 3: {
      const Eigen::Vector2d p = d.Displacement(0.5, 0.95);
      t.phi0 = d.Uniform(-kPi, kPi);
      t.family = "stroke, phi(0) fixed";
      t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(0)={:.4f}, stroke", p[0], p[1], t.phi0);
      break;
    }
    case 4: {
      const Eigen::Vector2d p = d.Displacement(0.0, 0.6);
      t.family = "open legs";
      t.periodic_legs = false;
      t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, phi(0)=0, phi(T)={:.4f}", p[0], p[1],
                         d.Signed(1.6, 3.0));
      break;
    }
    case 5: {
      const Eigen::Vector2d p = d.Displacement(0.3, 0.8);
      t.phi0 = d.Uniform(-1, 1);
      t.theta0 = Eigen::Vector2d(d.Uniform(0.3, kPi - 0.3), d.Uniform(kPi + 0.3, 2 * kPi - 0.3));
      t.family = "fixed start legs";
      t.periodic_legs = false;
      t.bc = fmt::format(
          "x(T)={:.4f}, y(T)={:.4f}, phi(0)={:.4f}, phi(T)={:.4f}, theta1(0)={:.4f}, "
          "theta2(0)={:.4f}",
          p[0], p[1], t.phi0, t.phi0 + d.Uniform(-1.5, 1.5), t.theta0[0], t.theta0[1]);
      break;
    }
    default: {
      t.family = "rotation";
      t.periodic_legs = false;
      t.bc = fmt::format("phi(0)=0, phi(T)={:.4f}", d.Signed(2.2, 3.1));
      if (d.Uniform(0, 1) < 0.5) {
        const Eigen::Vector2d p = d.Displacement(0.0, 0.4);
        t.bc = fmt::format("x(T)={:.4f}, y(T)={:.4f}, ", p[0], p[1]) + t.bc;
      }
      break;
    }
  }
  return t;
}
constexpr int kFamilies = 7;

// Strictly inside the box.
Eigen::Vector2d Inside(Eigen::Vector2d theta) {
  constexpr double kMargin = 0.05;
  theta[0] = std::clamp(theta[0], kMargin, kPi - kMargin);
  theta[1] = std::clamp(theta[1], kPi + kMargin, 2 * kPi - kMargin);
  return theta;
}

// A loop (ellipse with semi-axes a, b turned by `tilt`, `laps` turns, sense by sign) about
// `centre`, moved to start at the fixed start angles when there are any.
Eigen::MatrixXd Loop(const Target& target, Eigen::Vector2d centre, double a, double b, double tilt,
                     double laps, int n) {
  Eigen::MatrixXd theta(2, n + 1);
  Eigen::Matrix2d turn;
  turn << std::cos(tilt), -std::sin(tilt), std::sin(tilt), std::cos(tilt);
  auto offset = [&](double tau) {
    const double s = 2 * kPi * laps * tau;
    return Eigen::Vector2d(turn * Eigen::Vector2d(a * std::cos(s), b * std::sin(s)));
  };
  if (target.theta0[0] >= 0) centre = target.theta0 - offset(0.0);
  for (int k = 0; k <= n; ++k) theta.col(k) = Inside(centre + offset(double(k) / n));
  return theta;
}

std::vector<Eigen::MatrixXd> ReferenceGuesses(const Target& target, int n) {
  const Eigen::Vector2d centre(kPi / 2, 3 * kPi / 2);
  std::vector<Eigen::MatrixXd> guesses;
  for (double laps : {1.0, 2.0, 3.0}) {
    for (double sense : {1.0, -1.0}) {
      for (double radius : {0.4, 0.8}) {
        guesses.push_back(Loop(target, centre, radius, radius, 0.0, sense * laps, n));
      }
    }
  }
  for (double tilt : {kPi / 4, 3 * kPi / 4}) {
    for (double laps : {1.0, 2.0}) {
      for (double sense : {1.0, -1.0}) {
        guesses.push_back(Loop(target, centre, 1.2, 0.45, tilt, sense * laps, n));
      }
    }
  }
  for (const Eigen::Vector2d& c :
       {Eigen::Vector2d(kPi / 3, 5 * kPi / 3), Eigen::Vector2d(2 * kPi / 3, 4 * kPi / 3)}) {
    for (double laps : {1.0, 2.0}) {
      for (double sense : {1.0, -1.0})
        guesses.push_back(Loop(target, c, 0.35, 0.35, 0, sense * laps, n));
    }
  }
  for (const Eigen::Vector2d& c :
       {Eigen::Vector2d(0.5, kPi + 0.5), Eigen::Vector2d(kPi - 0.5, 2 * kPi - 0.5),
        Eigen::Vector2d(0.5, 2 * kPi - 0.5), Eigen::Vector2d(kPi - 0.5, kPi + 0.5)}) {
    for (double sense : {1.0, -1.0}) guesses.push_back(Loop(target, c, 0.35, 0.35, 0, sense, n));
  }
  if (!target.periodic_legs) {
    for (int direction = 0; direction < 8; ++direction) {
      const double a = direction * kPi / 4;
      Eigen::MatrixXd theta(2, n + 1);
      const Eigen::Vector2d start =
          target.theta0[0] >= 0
              ? target.theta0
              : Eigen::Vector2d(centre - 1.2 * Eigen::Vector2d(std::cos(a), std::sin(a)));
      for (int k = 0; k <= n; ++k) {
        theta.col(k) =
            Inside(start + 2.4 * double(k) / n * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
      guesses.push_back(theta);
    }
  }
  return guesses;
}

struct Reference {
  double energy = std::numeric_limits<double>::infinity();  // N = 400 (N = 200 where it failed)
  double coarse = std::numeric_limits<double>::infinity();  // the best N = 200
  bool box_active = false;
  int starts = 0, converged = 0;
  double seconds = 0.0;
};

bool trace = false, explain = false;  // --trace, --explain
std::string dump_path;                // --dump FILE: the reference's lowest path (with --explain)

Reference ComputeReference(const Target& target) {
  const BoundaryConditions bc = BoundaryConditions::Parse(target.bc);
  peers::TrapezoidalOptions coarse;
  coarse.intervals = kReferenceIntervals;
  coarse.box = true;
  coarse.interval_controls = true;
  Reference ref;
  std::vector<peers::TrapezoidalSolution> solved;
  for (const Eigen::MatrixXd& guess : ReferenceGuesses(target, kReferenceIntervals)) {
    peers::TrapezoidalSolution s = peers::SolveTrapezoidal(
        bc, coarse,
        peers::StartFromLegPath(guess, Eigen::Vector3d(0, 0, target.phi0), coarse.horizon));
    ++ref.starts;
    ref.seconds += s.seconds;
    if (explain)
      std::printf("  reference start %2d: E %.5f %s\n", ref.starts - 1, s.energy,
                  s.converged ? "" : "(failed)");

    if (!s.converged) continue;
    ++ref.converged;
    solved.push_back(std::move(s));
  }
  std::sort(solved.begin(), solved.end(),
            [](const auto& a, const auto& b) { return a.energy < b.energy; });
  peers::TrapezoidalOptions fine = coarse;
  fine.intervals = kRefinedIntervals;
  fine.warm = true;
  std::vector<double> refined_from;
  for (const auto& s : solved) {
    if (static_cast<int>(refined_from.size()) >= kRefined) break;
    if (std::any_of(refined_from.begin(), refined_from.end(),
                    [&](double e) { return std::abs(e - s.energy) <= 1e-6 * e; }))
      continue;
    refined_from.push_back(s.energy);
    ref.coarse = std::min(ref.coarse, s.energy);
    const peers::TrapezoidalSolution r = peers::SolveTrapezoidal(
        bc, fine, peers::Resample(s.x, kReferenceIntervals, kRefinedIntervals));
    ref.seconds += r.seconds;
    const peers::TrapezoidalSolution& kept = r.converged ? r : s;
    if (kept.energy < ref.energy) {
      ref.energy = kept.energy;
      ref.box_active = kept.touches_box;
      if (!dump_path.empty()) {
        std::ofstream out(dump_path);
        out.precision(17);
        out << "t,x,y,phi,theta1,theta2\n";
        const int nodes = static_cast<int>(kept.x.size()) / peers::kNodeVariables;
        for (int k = 0; k < nodes; ++k) {
          out << fine.horizon * k / (nodes - 1);
          for (int c = 0; c < 5; ++c) out << ',' << kept.x[peers::kNodeVariables * k + c];
          out << '\n';
        }
      }
    }
  }
  return ref;
}

nlohmann::json ToJson(const Reference& r) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"energy", number(r.energy)}, {"coarse", number(r.coarse)}, {"box_active", r.box_active},
          {"starts", r.starts},         {"converged", r.converged},   {"seconds", r.seconds}};
}

Reference FromJson(const nlohmann::json& j) {
  Reference r;
  if (j["energy"].is_number()) r.energy = j["energy"].get<double>();
  if (j["coarse"].is_number()) r.coarse = j["coarse"].get<double>();
  r.box_active = j["box_active"].get<bool>();
  r.starts = j["starts"].get<int>();
  r.converged = j["converged"].get<int>();
  r.seconds = j["seconds"].get<double>();
  return r;
}

struct Run {
  double energy = std::numeric_limits<double>::infinity();
  double seconds = 0.0;
  std::string route, verdict;
};

BoxSearchSettings box_settings;

Run ColdStart(const Target& target, unsigned seed) {
  ProblemSpec spec;
  spec.problem.bc = BoundaryConditions::Parse(target.bc);
  spec.box = true;
  spec.bc_text = target.bc;
  ShootSettings settings;
  settings.search.seed = seed;
  settings.search.box = box_settings;
  if (trace) {
    settings.search.trace = [](const std::string& line) { std::printf("    %s\n", line.c_str()); };
  }
  const auto start = std::chrono::steady_clock::now();
  const std::unique_ptr<ShootRun> shot = RunShoot(spec, settings, std::nullopt);
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const ShootReport& report = shot->report;
  if (report.status == ShootStatus::kConverged && report.best) {
    run.energy = report.best->energy();
    run.route = shot->found ? shot->found->best_origin.label : "";
    const auto* second = report.SecondOrderOf(report.best);
    run.verdict = second ? SecondOrderVerdictName(second->verdict) : "";
  }
  return run;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Arguments {
  unsigned seed = 1, search_seed = 1;
  int per_family = 6, only = -1, shard = 0, shards = 1;
  bool references_only = false;
  bool cached_only = false;  // targets without a cached reference are skipped, not computed
  std::string reference_path = "benchmarks/data/box_reference.json";
};

Arguments Parse(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool value = i + 1 < argc;
    if (arg == "--seed" && value)
      a.seed = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (arg == "--search-seed" && value)
      a.search_seed = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (arg == "--targets" && value)
      a.per_family = std::atoi(argv[++i]);
    else if (arg == "--only" && value)
      a.only = std::atoi(argv[++i]);
    else if (arg == "--reference" && value)
      a.reference_path = argv[++i];
    else if (arg == "--shard" && value)
      std::sscanf(argv[++i], "%d/%d", &a.shard, &a.shards);
    else if (arg == "--references-only")
      a.references_only = true;
    else if (arg == "--cached-only")
      a.cached_only = true;
    else if (arg == "--trace")
      trace = true;
    else if (arg == "--explain")
      explain = true;
    else if (arg == "--dump" && value)
      dump_path = argv[++i];
    else if (arg == "--box-patience" && value)
      box_settings.patience = std::atoi(argv[++i]);
    else if (arg == "--box-starts" && value)
      box_settings.max_starts = std::atoi(argv[++i]);
    else if (arg == "--box-intervals" && value)
      box_settings.screening_intervals = std::atoi(argv[++i]);
    else if (arg == "--no-abandon")
      box_settings.abandon_above_lowest = std::numeric_limits<double>::infinity();
    else if (arg == "--no-homotopy")
      box_settings.homotopy = false;
    else if (arg == "--no-neighbours")
      box_settings.neighbours = false;
    else
      throw std::invalid_argument("unknown or incomplete argument " + arg);
  }
  return a;
}

// Targets of one seed: per family, draws until `per_family` of them are box-active (at most
// four draws per kept target). References computed here are cached. With --shard K/M, the first
// per_family + 2 draws of each family are split over the shards by index and computed whatever
// their outcome (a later run without --shard takes what it needs from the merged caches).
std::vector<std::pair<Target, Reference>> BoxActiveTargets(const Arguments& a,
                                                           nlohmann::json& cache) {
  std::vector<std::pair<Target, Reference>> kept;
  int index = 0;
  for (int family = 0; family < kFamilies; ++family) {
    Draw d{std::mt19937(a.seed * 1000003u + static_cast<unsigned>(family))};
    int found = 0;
    const int draws = a.shards > 1 ? a.per_family + 2 : 4 * a.per_family;
    for (int draw = 0; draw < draws && (a.shards > 1 || found < a.per_family); ++draw) {
      const Target target = DrawTarget(family, d);
      const bool mine = (index++ % a.shards) == a.shard;
      if (!cache.contains(target.bc)) {
        if (!mine || a.cached_only) continue;  // another shard computes it
        const Reference r = ComputeReference(target);
        cache[target.bc] = ToJson(r);
        const std::string path =
            a.reference_path + (a.shards > 1 ? fmt::format(".{}", a.shard) : std::string());
        std::ofstream(path) << cache.dump(1) << '\n';
        std::printf("reference %-70s %10.5f (N = 200: %.5f)%s, %d/%d converged, %.1f s\n",
                    target.bc.c_str(), r.energy, r.coarse, r.box_active ? " box active" : "",
                    r.converged, r.starts, r.seconds);
        std::fflush(stdout);
      }
      const Reference r = FromJson(cache[target.bc]);
      if (!r.box_active || !std::isfinite(r.energy) || found >= a.per_family) continue;
      ++found;
      kept.emplace_back(target, r);
    }
  }
  return kept;
}

}  // namespace

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();  // as the CLI does (core/heap_reuse.h)
  const Arguments args = Parse(argc, argv);
  nlohmann::json cache = nlohmann::json::object();
  if (std::ifstream in(args.reference_path); in) in >> cache;
  const auto targets = BoxActiveTargets(args, cache);
  if (args.references_only) return 0;
  int within = 0, compared = 0;
  double worst = 0.0;
  std::vector<double> times;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (args.only >= 0 && static_cast<int>(t) != args.only) continue;
    const auto& [target, reference] = targets[t];
    if (explain) ComputeReference(target);
    const Run run = ColdStart(target, args.search_seed);
    const double excess = run.energy / reference.energy - 1.0;
    const bool ok = excess <= kAtOrBelow;
    ++compared;
    within += ok;
    worst = std::max(worst, excess);
    times.push_back(run.seconds);
    std::printf("%2zu %-22s %-82s ref %10.5f nauplius %10.5f %+7.2f%% %6.2f s %-9s %s%s\n", t,
                target.family.c_str(), target.bc.c_str(), reference.energy, run.energy,
                100 * excess, run.seconds, run.verdict.c_str(), run.route.c_str(),
                ok ? "" : "  MISS");
    std::fflush(stdout);
  }
  std::printf(
      "\nseed %u: %d/%d box-active targets at or below the multistart (%.1f %%, within %.1f %%); "
      "worst excess %+.2f %%; median time %.2f s, max %.2f s\n",
      args.seed, within, compared, compared ? 100.0 * within / compared : 0.0, 100 * kAtOrBelow,
      100 * worst, Median(times),
      times.empty() ? 0.0 : *std::max_element(times.begin(), times.end()));
  return 0;
}
