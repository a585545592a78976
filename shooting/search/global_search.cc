#include "nauplius/shooting/search/global_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <random>
#include <stdexcept>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/search/candidates.h"
#include "nauplius/shooting/search/direct_transcription.h"

namespace nauplius::shooting {

namespace {

using Clock = std::chrono::steady_clock;

// Direct-stage grid: 40 intervals were 2× cheaper than 60 per candidate (0.85 vs 1.63 ms per
// SQP iteration) and their costate fits (~1e-2) still led shooting to the same extremals.
constexpr int kSearchDirectIntervals = 40;

struct DirectCandidate {
  bool usable = false;
  double energy = 0.0, fit = 0.0;
  Nodes nodes;
};

// Features invariant under the symmetries of MODEL.md §2 (body-label and 2π shifts,
// rotations, time shifts, and the discrete ones — leg exchange and time reversal — which map
// ψ = θ1 − θ2 to −ψ and the net rotation to its opposite): the range of ψ along the path,
// canonical modulo 2π and reflection, and the size of the net rotation.
struct Invariants {
  double psi_low = 0.0, psi_width = 0.0, rotation = 0.0;
};

Invariants InvariantsOf(const Extremal& e) {
  Invariants inv;
  const auto& states = e.verification.states;
  if (states.empty()) return inv;
  double low = states.front()[3] - states.front()[4], high = low;
  for (const auto& z : states) {
    low = std::min(low, z[3] - z[4]);
    high = std::max(high, z[3] - z[4]);
  }
  const double two_pi = 2 * std::numbers::pi;
  auto wrap = [&](double a) { return a - two_pi * std::floor(a / two_pi); };
  inv.psi_width = high - low;
  inv.psi_low = std::min(wrap(low), wrap(-high));
  inv.rotation = std::abs(e.nodes(2, e.nodes.cols() - 1) - e.nodes(2, 0));
  return inv;
}

// A random costate start: q(0) from the BC (free angles random in the box), p(0) random with
// the transversality conditions at t = 0 imposed.
Nodes RandomCostateStart(const ShootingProblem& problem, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Matrix<double, 10, 1> z0 = Eigen::Matrix<double, 10, 1>::Zero();
  constexpr double kPi = std::numbers::pi;
  z0[3] = kPi * (0.15 + 0.7 * unit(rng));
  z0[4] = kPi * (1.15 + 0.7 * unit(rng));
  const double scale = std::pow(10.0, -0.5 + 1.5 * unit(rng));  // 0.3 … 10
  for (int i = 5; i < 10; ++i) z0[i] = scale * normal(rng);
  Nodes single(10, 1);
  single.col(0) = z0;
  ApplyFixedStartValues(problem.bc, single);
  z0 = single.col(0);
  // Free start components have zero costate (MODEL.md §6).
  const BoundarySystem system = problem.bc.System();
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) continue;
    for (int j = 5; j < 10; ++j) {
      if (system.start(r, j) != 0.0 && system.end.row(r).cwiseAbs().sum() == 0.0) z0[j] = 0.0;
    }
  }
  return NodesFromInitialState(problem, z0);
}

}  // namespace

void GlobalSearchOptions::Validate() const {
  if (starts < 1 || starts > kMaxStarts) {
    throw core::InputError(fmt::format("--starts must be between 1 and {}", kMaxStarts));
  }
  if (shoot_best < 1 || shoot_best > kMaxStarts) {
    throw core::InputError(fmt::format("--shoot-best must be between 1 and {}", kMaxStarts));
  }
  if (!(energy_window >= 0.0) || !std::isfinite(energy_window)) {
    throw core::InputError("--energy-window must be a number >= 0");
  }
  if (random_costate_starts < -1 || random_costate_starts > kMaxStarts) {
    throw core::InputError(
        fmt::format("--random-starts must be -1 (automatic) or between 0 and {}", kMaxStarts));
  }
  if (!(max_seconds >= 0.0) || !std::isfinite(max_seconds)) {
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  }
  if (threads < 1 || threads > core::kMaxThreads) {
    throw core::InputError(fmt::format("--threads must be between 1 and {}", core::kMaxThreads));
  }
  extremal.Validate();
}

bool SameExtremal(const Extremal& a, const Extremal& b) {
  const double scale = std::max({std::abs(a.energy()), std::abs(b.energy()), 1e-12});
  if (std::abs(a.energy() - b.energy()) > 1e-6 * scale) return false;
  const Invariants x = InvariantsOf(a), y = InvariantsOf(b);
  const double two_pi = 2 * std::numbers::pi;
  const double gap = std::abs(x.psi_low - y.psi_low);
  return std::min(gap, two_pi - gap) < 1e-3 && std::abs(x.psi_width - y.psi_width) < 1e-3 &&
         std::abs(x.rotation - y.rotation) < 1e-3;
}

GlobalSearchResult FindExtremals(const ShootingProblem& problem,
                                 const GlobalSearchOptions& options) {
  problem.Validate();
  options.Validate();
  const auto started = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - started).count(); };
  GlobalSearchResult result;
  const core::StopToken stop =
      options.max_seconds > 0.0 ? options.stop.WithDeadline(options.max_seconds) : options.stop;
  std::function<bool()> out_of_time = [&] {
    if (stop.stop_requested()) {
      result.time_limited = true;
      return true;
    }
    return false;
  };
  std::mutex mutex;
  SearchProgress progress;
  auto report = [&](const std::string& stage, int total) {
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(mutex);
    if (progress.stage != stage) progress.done = 0;
    progress.stage = stage;
    progress.total = total;
    ++progress.done;
    options.progress(progress);
  };

  // Stage 1: direct solutions of the candidates, costates fitted along them.
  DirectOptions direct_options;
  direct_options.intervals = kSearchDirectIntervals;
  direct_options.stop = stop;
  const std::vector<LegMotion> motions =
      CandidateLegMotions(problem, options.starts, options.seed, direct_options.intervals);
  result.candidates = static_cast<int>(motions.size());
  std::vector<DirectCandidate> direct(motions.size());
  core::ParallelFor(
      result.candidates, options.threads,
      [&](int i) {
        const DirectSolution solution = SolveDirect(
            problem, motions[i].theta, Eigen::Vector3d(0.0, 0.0, motions[i].phi0), direct_options);
        DirectCandidate& c = direct[i];
        c.energy = solution.energy;
        if (solution.feasible) {
          c.nodes = EstimateShootingNodes(problem, solution, &c.fit);
          // A poor costate fit means the path is not near an extremal (measured: shooting from
          // fits above ~0.1 failed); such candidates are not shot.
          c.usable = c.fit < 0.2 && c.nodes.allFinite();
        }
        report("direct", result.candidates);
      },
      out_of_time);
  for (const auto& c : direct) result.direct_converged += c.usable;
  result.direct_seconds = elapsed();

  // Stage 2: shoot the best distinct direct solutions (lowest energy first; direct energies
  // within 0.5 % are taken as the same basin) and, for open legs, random costate starts.
  std::vector<int> order;
  for (int i = 0; i < result.candidates; ++i) {
    if (direct[i].usable) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return direct[a].energy < direct[b].energy; });
  std::vector<Nodes> starts;
  std::vector<double> chosen;
  for (int i : order) {
    if (static_cast<int>(starts.size()) >= options.shoot_best) break;
    if (direct[i].energy > (1.0 + options.energy_window) * direct[order.front()].energy) break;
    const bool seen = std::any_of(chosen.begin(), chosen.end(), [&](double e) {
      return std::abs(e - direct[i].energy) <= 5e-3 * std::max(e, 1e-12);
    });
    if (seen) continue;
    chosen.push_back(direct[i].energy);
    starts.push_back(direct[i].nodes);
  }
  int random_starts = options.random_costate_starts;
  if (random_starts < 0) {
    bool legs_periodic = true;
    for (int leg : {3, 4}) {
      int couplings = 0;
      for (const auto& e : problem.bc.equations())
        couplings += e.component == leg && e.at_start == -e.at_end;
      legs_periodic &= couplings == 1;
    }
    random_starts = legs_periodic ? 0 : options.starts / 2;
  }
  std::mt19937 rng(options.seed ^ 0x9e3779b9u);
  for (int r = 0; r < random_starts && !out_of_time(); ++r) {
    try {
      starts.push_back(RandomCostateStart(problem, rng));
    } catch (const core::NumericalError&) {
      // The flow from this costate blew up before T: not a usable start.
    }
  }

  ExtremalOptions extremal_options = options.extremal;
  extremal_options.set_stop(stop);
  // Parallel across starts; a lone start gets the threads for its segments instead.
  const int parallel_runs = std::max(1, std::min(options.threads, static_cast<int>(starts.size())));
  extremal_options.shooting.threads = std::max(1, options.threads / parallel_runs);
  extremal_options.shooting.abandon_after = 25;
  extremal_options.shooting.progress = nullptr;
  std::vector<Extremal> attempts(starts.size());
  // One byte per flag: std::vector<bool> packs flags into shared words, which concurrent
  // workers must not write.
  std::vector<char> attempted(starts.size(), 0);
  core::ParallelFor(
      static_cast<int>(starts.size()), parallel_runs,
      [&](int i) {
        attempts[i] = SolveExtremal(problem, starts[i], extremal_options);
        attempted[i] = 1;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (attempts[i].converged()) {
            ++progress.converged;
            if (progress.best_energy == 0.0 || attempts[i].energy() < progress.best_energy) {
              progress.best_energy = attempts[i].energy();
            }
          }
        }
        report("shooting", static_cast<int>(starts.size()));
      },
      out_of_time);

  // Stage 3: distinct converged extremals, lowest energy first.
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    if (!attempted[i]) continue;
    ++result.shooting_runs;
    Extremal& a = attempts[i];
    const bool only_box = a.verification.only_box_unmet();
    if (a.converged()) ++result.converged_runs;
    auto& list = a.converged() ? result.extremals : result.outside_box;
    if (a.converged() || only_box) {
      const bool duplicate = std::any_of(list.begin(), list.end(),
                                         [&](const Extremal& e) { return SameExtremal(e, a); });
      if (!duplicate) list.push_back(std::move(a));
    } else if (!result.any_attempt ||
               a.verification.residual < result.best_failed.verification.residual) {
      result.best_failed = a;
      result.any_attempt = true;
    }
  }
  auto by_energy = [](const Extremal& a, const Extremal& b) { return a.energy() < b.energy(); };
  std::stable_sort(result.extremals.begin(), result.extremals.end(), by_energy);
  std::stable_sort(result.outside_box.begin(), result.outside_box.end(), by_energy);
  result.any_attempt |= !result.extremals.empty() || !result.outside_box.empty();
  result.seconds = elapsed();
  return result;
}

}  // namespace nauplius::shooting
