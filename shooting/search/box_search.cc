#include "nauplius/shooting/search/box_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/search/candidates.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/leg_conditions.h"
#include "nauplius/shooting/search/segments_for_energy.h"

namespace nauplius::shooting {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
const Eigen::Vector2d kCentre(kPi / 2, 3 * kPi / 2);

double SecondsSince(Clock::time_point started) {
  return std::chrono::duration<double>(Clock::now() - started).count();
}

// A verified extremal's chain: the shooting outcome and the finest direct solution it came
// from (the neighbouring structures are fitted to that path).
struct Chain {
  BoxExtremal best;
  DirectSolution finest;
};

class BoxSearch {
 public:
  BoxSearch(const ShootingProblem& problem, const BoxSearchRequest& request,
            const BoxSearchSettings& settings)
      : problem_(problem), request_(request), settings_(settings) {}

  BoxSearchResult Run() {
    Screen();
    ShootDistinct();
    if (settings_.homotopy && !Stopped()) FollowHomotopy();
    if (settings_.neighbours && !Stopped()) TryNeighbours();
    return std::move(result_);
  }

 private:
  bool Stopped() const { return request_.stop.stop_requested(); }
  void Trace(const std::string& line) const {
    if (request_.trace) request_.trace(line);
  }

  DirectOptions DirectOptionsFor(int intervals) const {
    DirectOptions direct;
    direct.method = DirectMethod::kInteriorPoint;
    direct.box = true;
    direct.intervals = intervals;
    direct.max_iterations = settings_.screening_iterations;
    direct.stop = request_.stop;
    direct.threads = 1;  // starts run in parallel, one thread each
    return direct;
  }

  // The multistart's direct solutions (B10), batch by batch; each batch's abandonment bound
  // comes from the batches before it, so the outcome does not depend on timing.
  void Screen() {
    const std::vector<BoxStart> starts =
        BoxStarts(problem_, settings_.screening_intervals, request_.unconstrained, request_.seed,
                  settings_.max_starts);
    const int tier0 = static_cast<int>(
        std::count_if(starts.begin(), starts.end(), [](const BoxStart& s) { return s.tier == 0; }));
    const int batch = 2 * std::max(1, request_.threads);
    double lowest = kInfinity;
    int since_lower = 0;
    for (int first = 0; first < static_cast<int>(starts.size()) && !Stopped(); first += batch) {
      const int last = std::min<int>(first + batch, int(starts.size()));
      DirectOptions direct = DirectOptionsFor(settings_.screening_intervals);
      direct.abandon_above_energy =
          lowest * std::max(settings_.abandon_above_lowest, 1.0 + request_.energy_window);
      std::vector<DirectSolution> solved(last - first);
      const auto started = Clock::now();
      core::ParallelFor(
          last - first, request_.threads,
          [&](int j) {
            const BoxStart& s = starts[first + j];
            DirectOptions options = direct;
            options.monotone_barrier = s.monotone_barrier;
            solved[j] = SolveDirect(problem_, s.theta, Eigen::Vector3d(0, 0, s.phi0), options);
          },
          [&] { return Stopped(); });
      result_.direct_seconds += SecondsSince(started);
      for (int j = 0; j < last - first; ++j) {
        const BoxStart& s = starts[first + j];
        DirectSolution& path = solved[j];
        ++result_.starts;
        Trace(fmt::format("box direct {:<58} E {:10.5f} {} ({} iterations)", s.label, path.energy,
                          DirectTerminationName(path.termination), path.iterations));
        if (request_.progress) request_.progress(result_.starts, int(starts.size()));
        if (!path.converged) {
          ++since_lower;
          continue;
        }
        ++result_.direct_converged;
        if (path.energy < lowest * (1 - settings_.improvement)) {
          since_lower = 0;
        } else {
          ++since_lower;
        }
        lowest = std::min(lowest, path.energy);
        screened_.push_back({s.label, std::move(path)});
      }
      if (last >= tier0 && since_lower >= settings_.patience) {
        Trace(fmt::format("box multistart: no lower direct solution in the last {} starts",
                          since_lower));
        break;
      }
    }
  }

  // The distinct screening solutions within refine_window of the lowest (at most max_refined)
  // refined to twice the grid (or kept as they are where that does not converge); then those within
  // the energy window of the lowest refined one, lowest first, while they can still lead below the
  // lowest verified extremal, shot (B9).
  void ShootDistinct() {
    std::vector<std::pair<std::string, DirectSolution>> refined;
    for (const auto* screened :
         Distinct(screened_, settings_.refine_window, settings_.max_refined)) {
      if (Stopped()) return;
      DirectSolution finer = Refined(screened->second);
      // A refinement that stops short (an iteration limit) leaves the screening solution,
      // still a guess for the shooting: dropping it can leave the box stage with nothing.
      refined.emplace_back(screened->first, finer.converged ? std::move(finer) : screened->second);
    }
    int shot = 0;
    for (const auto* candidate : Distinct(refined, request_.energy_window, settings_.max_shot)) {
      const auto& [label, path] = *candidate;
      if (Stopped()) break;
      if (path.energy > best_energy_ * (1 + settings_.discretization_margin)) break;
      ++shot;
      Keep(ShootFromDirect(path, label, BoxRoute::kMultistart), BoxRoute::kMultistart,
           "box multistart: " + label);
    }
  }

  // At most `count` solutions with distinct energies (relative difference above
  // same_direct_energy) within `window` of the lowest, lowest first.
  std::vector<const std::pair<std::string, DirectSolution>*> Distinct(
      std::vector<std::pair<std::string, DirectSolution>>& solutions, double window,
      int count) const {
    std::stable_sort(solutions.begin(), solutions.end(), [](const auto& a, const auto& b) {
      return a.second.energy < b.second.energy;
    });
    std::vector<const std::pair<std::string, DirectSolution>*> out;
    for (const auto& s : solutions) {
      if (static_cast<int>(out.size()) >= count) break;
      const double e = s.second.energy;
      if (e > (1.0 + window) * solutions.front().second.energy) break;
      if (std::any_of(out.begin(), out.end(), [&](const auto* o) {
            return std::abs(o->second.energy - e) <= settings_.same_direct_energy * e;
          })) {
        continue;
      }
      out.push_back(&s);
    }
    return out;
  }

  int SegmentsFor(double energy) const {
    return request_.auto_segments ? SegmentsForEnergy(energy, problem_.horizon, problem_.segments)
                                  : problem_.segments;
  }

  // The multi-arc extremal from one direct solution (docs/box.md B9): the structure read off it
  // first; then off the direct solution refined to 2N, 4N, … intervals (up to
  // refined_intervals; repairs only on the finest) while no extremal has converged or the
  // lowest lies above the direct solutions' Richardson limit (order 2) — so a structure that
  // converged to a higher extremal nearby is not the last word; last, without any converged
  // extremal, the repairs on the first grid. Repairs (seconds each on fine grids) are spent only
  // while the search has no verified extremal, and a chain whose Richardson limit lies above
  // the lowest verified extremal ends: it cannot lead lower.
  Chain ShootFromDirect(const DirectSolution& first, const std::string& label, BoxRoute route) {
    const int segments = SegmentsFor(first.energy);
    BoxCandidate candidate{label, route, {}, {}, {}, false, 0.0};
    auto shoot = [&](const DirectSolution& path, int repairs, int abandon_after) {
      ExtremalOptions options = request_.extremal;
      options.shooting.abandon_after = abandon_after;
      // With a verified extremal in hand, a structure that does not converge quickly is not
      // worth a long solve (measured: one stalled 60-arc solve took 138 s at 100 iterations).
      if (std::isfinite(best_energy_)) {
        options.shooting.max_iterations =
            std::min(options.shooting.max_iterations, settings_.verified_max_iterations);
        options.shooting.dense_fallback = false;
      }
      BoxExtremal found = SolveBoxExtremal(problem_, path, segments, options, repairs);
      for (const BoxSolveAttempt& a : found.attempts) {
        Trace("box shoot " + a.structure + " -> " + a.outcome);
      }
      candidate.attempts.insert(candidate.attempts.end(), found.attempts.begin(),
                                found.attempts.end());
      return found;
    };
    auto chain = [&](const DirectSolution& path) {
      candidate.intervals.push_back(int(path.q.cols()) - 1);
      candidate.direct_energies.push_back(path.energy);
    };
    chain(first);
    const int abandon_after = request_.extremal.shooting.abandon_after;
    Chain out{shoot(first, 0, abandon_after), first};
    DirectSolution path = first;
    while (!Stopped() && 2 * (path.q.cols() - 1) <= settings_.refined_intervals) {
      DirectSolution finer = Refined(path);
      if (!finer.converged || Stopped()) break;
      chain(finer);
      const double limit = finer.energy - (path.energy - finer.energy) / 3;
      if (out.best.converged() &&
          out.best.extremal.energy() <= limit * (1 + settings_.limit_slack)) {
        break;
      }
      if (best_energy_ < limit * (1 - settings_.limit_slack)) break;
      const bool finest = 2 * (finer.q.cols() - 1) > settings_.refined_intervals;
      const bool verified = std::isfinite(best_energy_);
      BoxExtremal next = finest ? shoot(finer, verified ? 0 : kMaxBoxRepairs,
                                        verified ? abandon_after : settings_.finest_abandon_after)
                                : shoot(finer, 0, abandon_after);
      if (next.converged() &&
          (!out.best.converged() || next.extremal.energy() < out.best.extremal.energy())) {
        out.best = std::move(next);
        out.finest = finer;
      }
      path = std::move(finer);
    }
    if (!out.best.converged() && !Stopped() && !std::isfinite(best_energy_)) {
      out.best = shoot(first, kMaxBoxRepairs, abandon_after);
    }
    candidate.converged = out.best.converged();
    candidate.energy = out.best.extremal.energy();
    result_.candidates.push_back(std::move(candidate));
    return out;
  }

  DirectSolution Refined(const DirectSolution& path) {
    const auto started = Clock::now();
    DirectOptions options = DirectOptionsFor(settings_.screening_intervals);
    options.threads = request_.threads;  // one refinement at a time
    DirectSolution finer = RefineDirect(problem_, path, options);
    result_.direct_seconds += SecondsSince(started);
    Trace(fmt::format("box direct refined to N = {:<9} E {:10.5f} {} ({} iterations)",
                      finer.q.cols() - 1, finer.energy, DirectTerminationName(finer.termination),
                      finer.iterations));
    return finer;
  }

  void Keep(Chain chain, BoxRoute route, const std::string& label) {
    if (!chain.best.converged()) return;
    best_energy_ = std::min(best_energy_, chain.best.extremal.energy());
    chains_.push_back({label, chain.finest});
    result_.found.push_back({std::move(chain.best.extremal), route, label});
  }

  // The structures next to the lowest verified extremal's, shot from its finest direct path;
  // a lower one found has its own neighbours tried in turn (at most three rounds).
  void TryNeighbours() {
    constexpr int kRounds = 3;
    for (int round = 0; round < kRounds && !Stopped() && !result_.found.empty(); ++round) {
      const std::size_t best = Lowest();
      const Extremal parent = result_.found[best].extremal;
      const DirectSolution path = chains_[best].second;
      const std::string parent_label = result_.found[best].label;
      std::vector<NeighbourStructure> neighbours =
          NeighbouringStructures(problem_, parent, SegmentsFor(parent.energy()));
      if (static_cast<int>(neighbours.size()) > settings_.max_neighbours) {
        neighbours.resize(settings_.max_neighbours);
      }
      bool lower = false;
      for (const NeighbourStructure& n : neighbours) {
        if (Stopped()) break;
        double fit = 0.0;
        const Nodes guess = EstimateShootingNodes(problem_, n.structure, path, &fit);
        if (!guess.allFinite()) continue;
        Extremal e = SolveExtremal(problem_, n.structure, guess, request_.extremal);
        Trace(fmt::format("box neighbour ({}) {} -> {} E {:.8f}", n.change, n.structure.Describe(),
                          e.converged() ? "converged" : "failed", e.energy()));
        if (!e.converged() || !(e.energy() < parent.energy() * (1 - 1e-9))) continue;
        lower = true;
        BoxExtremal found;
        found.extremal = std::move(e);
        Keep({std::move(found), path}, BoxRoute::kNeighbour,
             fmt::format("box neighbour of {}: {}", parent_label, n.change));
      }
      if (!lower) break;
    }
  }

  std::size_t Lowest() const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < result_.found.size(); ++i) {
      if (result_.found[i].extremal.energy() < result_.found[best].extremal.energy()) best = i;
    }
    return best;
  }

  // The box homotopy (B10): the lowest unconstrained extremal's leg path (legs moved by 2π
  // towards the box where the BC leaves them free) in the box scaled about its centre until the
  // path fits, then the scale brought down to 1 in geometric steps, each direct solve started
  // from the last solution pressed into the smaller box (the parts outside it moved onto its
  // faces, the rest unchanged: where the legs first touch, boundary arcs appear). The final
  // solution is shot as in B9 when it lies within the energy window of the multistart's.
  void FollowHomotopy() {
    const UnconstrainedPaths& from = request_.unconstrained;
    if (from.extremals.empty()) return;
    const int n = settings_.screening_intervals;
    Eigen::MatrixXd theta = ResampleLegPath(from.extremals.front().second, n);
    const LegConditions legs[2] = {ConditionsOf(problem_.bc, 0), ConditionsOf(problem_.bc, 1)};
    const double reach = CentreOnTheBox(legs, theta);
    constexpr double kInside = 0.02;  // radians inside the scaled faces
    const double first_scale = (reach + kInside) / (kPi / 2);
    if (!(first_scale > 1.0)) return;
    const double phi0 = from.extremal_phi0.empty() ? 0.0 : from.extremal_phi0.front();
    DirectSolution current;
    for (int step = 0; step <= settings_.homotopy_steps && !Stopped(); ++step) {
      const double scale = std::pow(first_scale, 1.0 - double(step) / settings_.homotopy_steps);
      if (step > 0) theta = current.q.bottomRows(2);
      const double half = scale * kPi / 2 - kInside;
      for (Eigen::Index k = 0; k < theta.cols(); ++k) {
        for (int leg = 0; leg < 2; ++leg) {
          theta(leg, k) = std::clamp(theta(leg, k), kCentre[leg] - half, kCentre[leg] + half);
        }
      }
      DirectOptions options = DirectOptionsFor(n);
      options.threads = request_.threads;
      options.box_scale = scale;
      const auto started = Clock::now();
      current = SolveDirect(problem_, theta, Eigen::Vector3d(0, 0, step ? current.q(2, 0) : phi0),
                            options);
      result_.direct_seconds += SecondsSince(started);
      Trace(
          fmt::format("box homotopy scale {:.4f}: E {:10.5f} {} ({} iterations, {} nodes on faces)",
                      scale, current.energy, DirectTerminationName(current.termination),
                      current.iterations, current.on_face.sum()));
      if (!current.converged) return;
    }
    const double lowest = screened_.empty() ? kInfinity : screened_.front().second.energy;
    if (current.energy > (1.0 + request_.energy_window) * lowest) return;
    const std::string label = fmt::format("box homotopy from scale {:.3f}", first_scale);
    Keep(ShootFromDirect(current, label, BoxRoute::kHomotopy), BoxRoute::kHomotopy, label);
  }

  const ShootingProblem& problem_;
  const BoxSearchRequest& request_;
  const BoxSearchSettings& settings_;
  std::vector<std::pair<std::string, DirectSolution>> screened_;  // converged, by start
  std::vector<std::pair<std::string, DirectSolution>> chains_;    // per found extremal
  double best_energy_ = kInfinity;                                // lowest verified
  BoxSearchResult result_;
};

}  // namespace

const char* BoxRouteName(BoxRoute route) {
  switch (route) {
    case BoxRoute::kMultistart:
      return "multistart";
    case BoxRoute::kNeighbour:
      return "neighbour structure";
    case BoxRoute::kHomotopy:
      return "box homotopy";
  }
  return "multistart";
}

BoxSearchResult SearchInsideTheBox(const ShootingProblem& problem, const BoxSearchRequest& request,
                                   const BoxSearchSettings& settings) {
  BoxSearch search(problem, request, settings);
  return search.Run();
}

}  // namespace nauplius::shooting
