#include "nauplius/shooting/search/global_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>

#include "nauplius/core/background_loop.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/search/box_structure.h"
#include "nauplius/shooting/search/candidates.h"
#include "nauplius/shooting/search/canonical_frame.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/leg_conditions.h"

namespace nauplius::shooting {

namespace {

using Clock = std::chrono::steady_clock;

// Direct-stage grid: 40 intervals were 2× cheaper than 60 per candidate (0.85 vs 1.63 ms per
// SQP iteration) and their costate fits (~1e-2) still led shooting to the same extremals.
constexpr int kSearchDirectIntervals = 40;
// Candidates solved per batch before the promising ones are shot (4 per thread on 2 cores).
constexpr int kBatch = 8;
// A poor costate fit means the path is not near an extremal (measured: shooting from fits
// above ~0.1 failed); such candidates are not shot.
constexpr double kUsableFit = 0.2;
// Direct energies closer than this (relative) are taken as the same basin: one is shot.
constexpr double kSameDirectEnergy = 5e-3;
// The box stage gets the unconstrained extremals' leg paths on this many intervals.
constexpr int kBoxPathSamples = 200;
// Random costate starts for open legs (when automatic), tried after the first batch.
constexpr int kRandomCostateStarts = 6;
// A problem this close to the time-shift symmetry (in its φ offset) is started from the
// symmetric problem's extremals.
constexpr double kNearSymmetry = 0.3;
constexpr int kHomotopySteps = 4;
// Far targets: a displacement beyond kFarTarget is reached from kEasyTargetSize by growth
// steps of kTargetGrowth.
constexpr double kFarTarget = 1.0;
constexpr double kEasyTargetSize = 0.7;
constexpr double kTargetGrowth = 1.4;
// Loops of these lap counts (sense by sign) and radius about (π/2, 3π/2) start the far-target
// direct stage.
constexpr double kFarLoopLaps[] = {2, -2, 1, -1, 3, -3};
constexpr double kFarLoopRadius = 0.5;
// The far-target direct stage (docs/methods.md §M6, "Far targets"): the search's 40-interval
// transcription resolves strokes of a few hundred units of energy too coarsely for a costate
// fit (measured at |(x, y)(T)| = 2.04: every fit unusable), so far targets also get
// interior-point solutions on this finer grid from the loops of kFarLoopLaps, refined once to
// twice the grid, shot with this iteration budget (measured: a direct solution at N = 400 given
// as a guess converged at K = 60 in 100–300 iterations).
constexpr int kFarDirectIntervals = 200;
constexpr int kFarDirectIterations = 1000;
constexpr int kFarShootingIterations = 300;

struct DirectCandidate {
  bool solved = false, usable = false, shot = false;
  std::string outcome;  // the SQP's termination, for the trace
  double energy = 0.0, fit = 0.0;
  Nodes nodes;
  DirectSolution path;
};

// The finer direct stage for the starts that are shot: the coarse path resampled at
// kRefinedIntervals and solved again, its costates fitted anew (a coarse path can sit far
// along a nearly flat valley of near-degenerate extremals, where shooting crawls).
constexpr int kRefinedIntervals = 120;

struct Start {
  Nodes nodes;
  SearchOrigin origin;
  double direct_energy = 0.0;
};

bool LegsPeriodic(const BoundaryConditions& bc) {
  for (int leg : {3, 4}) {
    int couplings = 0;
    for (const auto& e : bc.equations()) couplings += e.component == leg && e.at_start == -e.at_end;
    if (couplings != 1) return false;
  }
  return true;
}

// A random costate start: q(0) from the BC (free angles random in the box), p(0) random with
// the transversality conditions at t = 0 imposed.
Nodes RandomCostateStart(const ShootingProblem& problem, std::mt19937& rng,
                         const core::StopToken& stop) {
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
  // Free start components have zero costate (docs/model.md §6).
  const BoundarySystem system = problem.bc.System();
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) continue;
    for (int j = 5; j < 10; ++j) {
      if (system.start(r, j) != 0.0 && system.end.row(r).cwiseAbs().sum() == 0.0) z0[j] = 0.0;
    }
  }
  return NodesFromInitialState(problem, z0, stop);
}

class GlobalSearch {
 public:
  GlobalSearch(const ShootingProblem& problem, const GlobalSearchOptions& options)
      : problem_(problem),
        options_(options),
        stop_(options.max_seconds > 0.0 ? options.stop.WithDeadline(options.max_seconds)
                                        : options.stop),
        started_(Clock::now()) {
    direct_options_.intervals = kSearchDirectIntervals;
    direct_options_.stop = stop_;
    // The SQP's candidates converge in 38–174 iterations: with a limit of 30 most ended
    // infeasible and the random-target benchmark found 34/40, with 100 it finds 40/40 at the
    // same median time (benchmarks/README.md, "search_quality"). 100 became possible once the
    // continuation rejected corrector jumps between branches (docs/methods.md §M7): before,
    // the other symmetric members this reaches made the atlas's continuations crawl.
    direct_options_.max_iterations = 100;
    direct_options_.abandon_after = 0;
    // Near-symmetric problems (a φ offset within 0.3 of a whole turn) are nearly singular;
    // measured: without the regularization the direct stage found no usable start near
    // φ(T) − φ(0) = 0 (benchmarks/README.md, "search_quality").
    direct_options_.phase_gauge_below = 0.3;
    extremal_options_ = options.extremal;
    extremal_options_.set_stop(stop_);
    extremal_options_.shooting.abandon_after = 25;

    extremal_options_.shooting.progress = nullptr;
    const bool box = options.extremal.verification.require_box;
    motions_ = CandidateLegMotions(problem, options.starts, options.seed, kSearchDirectIntervals,
                                   box, stop_);
    tier0_ = std::min<int>(CandidateTierSize(problem, 0, box), int(motions_.size()));
    direct_.resize(motions_.size());
  }

  GlobalSearchResult Run() {
    result_.candidates = 0;
    ShootAll(NearSymmetricStarts());
    // Both far-target stages (docs/methods.md §M6): measured on the ray (0.1, 0.5)·s, the far
    // direct stage alone reached 152.401, 230.897, 342.830, 603.014, 865.057 at s = 2, 2.5, 3,
    // 4, 5; the homotopy 144.642 (lower), 234.873, 408.705 at s = 2, 2.5, 3 and nothing at s ≥ 4.
    FarTargetDirectStage();
    FollowTargetHomotopy();
    std::unique_ptr<core::BackgroundLoop> ahead;  // the next batch, begun on idle cores
    for (int first = 0; first < static_cast<int>(motions_.size()); first += kBatch) {
      const int last = BatchEnd(first);
      RecordDirectBatch(first, last, ahead ? FinishAhead(*ahead) : SolveDirectBatch(first, last));
      ahead.reset();
      if (Stopped()) break;
      std::vector<Start> starts = PromisingStarts();
      if (options_.threads > 1 && last < static_cast<int>(motions_.size())) {
        ahead = BeginAhead(last, BatchEnd(last));
      }
      ShootAll(starts);
      if (RandomCostatesDue()) ShootAll(RandomCostateStarts());
      if (Stopped() || NoLongerImproving() || BoxActiveAfterTierZero()) break;
    }
    if (ahead) AbandonAhead(*ahead, last_ahead_);
    if (!Stopped()) BoxStage();
    // A deadline during candidate generation leaves fewer motions than asked: time-limited.
    if (result_.stop_message.empty()) Stopped();
    if (result_.stop_message.empty()) SetStop(SearchStop::kBudgetSpent, "candidate budget spent");
    return Finish();
  }

 private:
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  void SetStop(SearchStop stop, std::string message) {
    result_.stop = stop;
    result_.stop_message = std::move(message);
  }

  bool Stopped() {
    if (!stop_.stop_requested()) return false;
    result_.time_limited = true;
    SetStop(SearchStop::kStopped, std::string("stopped: ") + stop_.reason());
    return true;
  }

  // The stopping rule: after tier 0, no lower extremal in the last kNoImprovementCandidates
  // candidates. Without any extremal yet the search goes on through the budget.
  bool NoLongerImproving() {
    if (result_.candidates < tier0_ || extremals_.empty()) return false;
    // Inside the box the topologies are fewer (loops about its centre): half the patience.
    const int patience = options_.extremal.verification.require_box ? kNoImprovementCandidates / 2
                                                                    : kNoImprovementCandidates;
    if (result_.candidates - last_improvement_ < patience) return false;
    SetStop(SearchStop::kNoImprovement, fmt::format("no lower extremal in the last {} candidates",
                                                    result_.candidates - last_improvement_));
    return true;
  }

  int BatchEnd(int first) const { return std::min<int>(first + kBatch, int(motions_.size())); }

  void SolveCandidate(int i, const DirectOptions& options) {
    const DirectSolution solution = SolveDirect(
        problem_, motions_[i].theta, Eigen::Vector3d(0.0, 0.0, motions_[i].phi0), options);
    DirectCandidate& c = direct_[i];
    c.solved = true;
    c.energy = solution.energy;
    c.outcome = fmt::format("{} after {} iterations, violation {:.1e}",
                            DirectTerminationName(solution.termination), solution.iterations,
                            solution.constraint_violation);
    if (solution.feasible) {
      c.nodes = EstimateShootingNodes(problem_, solution, &c.fit);
      c.usable = c.fit < kUsableFit && c.nodes.allFinite();
      c.path = solution;
    }
    Report("direct", int(motions_.size()));
  }

  // The direct solves of candidates [first, last) into direct_; returns its seconds.
  double SolveDirectBatch(int first, int last) {
    const auto batch_started = Clock::now();
    core::ParallelFor(
        last - first, options_.threads, [&](int j) { SolveCandidate(first + j, direct_options_); },
        [&] { return stop_.stop_requested(); });
    return std::chrono::duration<double>(Clock::now() - batch_started).count();
  }

  // The next batch begun while this one's starts are shot, on cores the shooting leaves idle
  // (its refinement runs on one): a direct solve depends on its motion only and writes only
  // its own direct_ entry, which nothing reads before RecordDirectBatch, so the search's
  // outcome is that of solving the batches one after the other. Its solves stop with the
  // search or when the batch is abandoned (ahead_stop_).
  std::unique_ptr<core::BackgroundLoop> BeginAhead(int first, int last) {
    ahead_stop_ = stop_.WithDeadline(0.0);
    ahead_options_ = direct_options_;
    ahead_options_.stop = ahead_stop_;
    last_ahead_ = {first, last};
    return std::make_unique<core::BackgroundLoop>(
        last - first, [this, first](int j) { SolveCandidate(first + j, ahead_options_); });
  }

  // The rest of the batch begun early, at full speed; the seconds the search waited for it.
  double FinishAhead(core::BackgroundLoop& ahead) {
    const auto started = Clock::now();
    ahead.Finish(options_.threads);
    return std::chrono::duration<double>(Clock::now() - started).count();
  }

  // The search ended before the batch begun early was needed: its solves are cut short and
  // forgotten (never recorded, as if never begun).
  void AbandonAhead(core::BackgroundLoop& ahead, std::pair<int, int> range) {
    ahead_stop_.Cancel();
    ahead.Abandon();
    for (int i = range.first; i < range.second; ++i) direct_[i] = DirectCandidate{};
  }

  void RecordDirectBatch(int first, int last, double seconds) {
    for (int i = first; i < last; ++i) {
      result_.candidates += direct_[i].solved;
      result_.direct_converged += direct_[i].usable;
      Trace(fmt::format("direct {:3d} {:<50} E {:10.5f} fit {:.3f}{} ({})", i, motions_[i].label,
                        direct_[i].energy, direct_[i].fit, direct_[i].usable ? "" : " (unusable)",
                        direct_[i].outcome));
    }
    result_.direct_seconds += seconds;
  }

  // The usable direct solutions not yet shot whose energy is within the window of the best so
  // far, one per basin (direct energies within kSameDirectEnergy), lowest first.
  std::vector<Start> PromisingStarts() {
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(direct_.size()); ++i) {
      if (direct_[i].usable && !direct_[i].shot) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return direct_[a].energy < direct_[b].energy; });
    double reference = best_energy_;
    for (const auto& c : direct_) {
      if (c.usable) reference = std::min(reference, c.energy);
    }
    std::vector<Start> starts;
    for (int i : order) {
      if (static_cast<int>(starts.size()) >= options_.shoot_best) break;
      if (direct_[i].energy > (1.0 + options_.energy_window) * reference) break;
      const double e = direct_[i].energy;
      direct_[i].shot = true;  // either shot now or the same basin as one that was
      const bool seen = std::any_of(shot_energies_.begin(), shot_energies_.end(), [&](double s) {
        return std::abs(s - e) <= kSameDirectEnergy * std::max(s, 1e-12);
      });
      if (seen) continue;
      shot_energies_.push_back(e);
      starts.push_back(
          {direct_[i].nodes, {SearchStage::kDirect, i, motions_[i].tier, motions_[i].label}, e});
    }
    return starts;
  }

  // With the box, when no extremal inside it is known or a lower one leaves it (so the box
  // must be active at the optimum): interior-point direct solutions from loops strictly inside
  // the box, their active bounds read as arc structures, and the multi-arc shooting
  // (box_structure.h). A problem whose unconstrained optimum fits skips this stage.
  bool BoxStageNeeded() const {
    if (!options_.extremal.verification.require_box) return false;
    if (extremals_.empty()) return true;
    if (result_.outside_box.empty()) return false;
    double inside = std::numeric_limits<double>::infinity();
    for (const Extremal& e : extremals_) inside = std::min(inside, e.energy());
    for (const Extremal& e : result_.outside_box) {
      if (e.energy() < inside * (1.0 - kSameEnergy)) return true;
    }
    return false;
  }

  // The random-costate starts run once, after the first batch; with the box only once tier 0
  // is done, and not at all when the box is active then (BoxActiveAfterTierZero): they can
  // only add unconstrained extremals, which then leave the box like the others (measured on
  // the rotation with the box: 6 such shootings, 0.28 s of its 2.3 s, none inside).
  bool RandomCostatesDue() {
    if (random_costates_done_) return false;
    const bool box = options_.extremal.verification.require_box;
    if (box && result_.candidates < tier0_) return false;
    random_costates_done_ = true;
    return !(box && extremals_.empty() && !result_.outside_box.empty());
  }

  // After tier 0 with the box, extremals that leave it and none inside: the box is active at
  // the optimum, and more unconstrained candidates only find more of the same.
  bool BoxActiveAfterTierZero() {
    if (!options_.extremal.verification.require_box || result_.candidates < tier0_) return false;
    if (!extremals_.empty() || result_.outside_box.empty()) return false;
    SetStop(SearchStop::kBoxActive, "the unconstrained extremals leave the box: box stage");
    return true;
  }

  // The box stage (box_search.h) with what the unconstrained search found: its usable direct
  // solutions and the extremals that leave the box, lowest first.
  void BoxStage() {
    if (!BoxStageNeeded()) return;
    BoxSearchRequest request;
    request.extremal = extremal_options_;
    request.energy_window = options_.energy_window;
    request.seed = options_.seed;
    request.threads = options_.threads;
    request.auto_segments = options_.auto_segments;
    request.stop = stop_;
    request.unconstrained = UnconstrainedPathsForTheBox();
    request.trace = [this](const std::string& line) { Trace(line); };
    request.progress = [this](int, int total) { Report("box", total); };
    BoxSearchResult box = SearchInsideTheBox(problem_, request, options_.box);
    result_.candidates += box.starts;
    result_.direct_converged += box.direct_converged;
    result_.direct_seconds += box.direct_seconds;
    for (BoxCandidate& c : box.candidates) result_.box_candidates.push_back(std::move(c));
    for (std::size_t i = 0; i < box.found.size(); ++i) {
      BoxFinding& f = box.found[i];
      Record(std::move(f.extremal), {SearchStage::kBox, int(i), -1, f.label, f.route});
    }
  }

  UnconstrainedPaths UnconstrainedPathsForTheBox() const {
    UnconstrainedPaths paths;
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(direct_.size()); ++i) {
      if (direct_[i].usable) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return direct_[a].energy < direct_[b].energy; });
    for (int i : order)
      paths.candidates.emplace_back(motions_[i].label, direct_[i].path.q.bottomRows(2));
    std::vector<const Extremal*> outside;
    for (const Extremal& e : result_.outside_box) outside.push_back(&e);
    std::stable_sort(outside.begin(), outside.end(), [](const Extremal* a, const Extremal* b) {
      return a->energy() < b->energy();
    });
    for (const Extremal* e : outside) {
      paths.extremals.emplace_back(fmt::format("E {:.6g}", e->energy()),
                                   EqualGridAngles(*e, kBoxPathSamples));
      paths.extremal_phi0.push_back(e->verification.states.front()[2]);
    }
    return paths;
  }

  // An extremal's leg angles at `n` + 1 equal times, interpolated linearly between the
  // verification's samples.
  Eigen::MatrixXd EqualGridAngles(const Extremal& e, int n) const {
    const std::vector<double>& t = e.verification.times;
    const auto& z = e.verification.states;
    Eigen::MatrixXd theta(2, n + 1);
    std::size_t j = 0;
    for (int k = 0; k <= n; ++k) {
      const double tk = problem_.horizon * k / n;
      while (j + 2 < t.size() && t[j + 1] < tk) ++j;
      const double w =
          t[j + 1] > t[j] ? std::clamp((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
      theta.col(k) = (1 - w) * z[j].segment<2>(3) + w * z[j + 1].segment<2>(3);
    }
    return theta;
  }

  static Eigen::MatrixXd FarLoop(double laps, int intervals) {
    constexpr double kPi = std::numbers::pi;
    Eigen::MatrixXd theta(2, intervals + 1);
    for (int k = 0; k <= intervals; ++k) {
      const double s = 2 * kPi * laps * k / intervals;
      theta(0, k) = kPi / 2 + kFarLoopRadius * std::cos(s);
      theta(1, k) = 3 * kPi / 2 + kFarLoopRadius * std::sin(s);
    }
    return theta;
  }

  // Near-symmetric problems (docs/methods.md §M6, "Near-symmetric problems"): solve the
  // nearest problem with the time-shift symmetry, whose extremals come in families z_δ (time
  // shifts, with a body-label shift where φ(0) is fixed); to first order in the φ offset v the
  // energy along the family is E0 + v·p_φ(δ), so the extremals of the actual problem sit near
  // the phases δ where p_φ is extreme. Those family members are the starts.
  std::vector<Start> NearSymmetricStarts() {
    const double defect = problem_.bc.time_shift_defect();
    if (!(defect > 1e-12 && defect < kNearSymmetry) || options_.extremal.verification.require_box) {
      return {};
    }
    ShootingProblem symmetric = problem_;
    symmetric.bc = *problem_.bc.NearestTimeShiftSymmetric();
    const GlobalSearchResult found = FindExtremals(symmetric, options_);
    std::vector<Start> starts;
    for (std::size_t e = 0; e < found.extremals.size() && e < 2; ++e) {
      for (double delta : ExtremePhases(found.extremals[e])) {
        try {
          starts.push_back(
              {ShiftedFamilyMember(found.extremals[e], delta),
               {SearchStage::kNearSymmetric, int(e), -1, fmt::format("phase {:.4g}", delta)},
               found.extremals[e].energy()});
        } catch (const core::NumericalError&) {
          // The shifted trajectory cannot be integrated: not a usable start.
        }
      }
    }
    return starts;
  }

  // The phases δ ∈ [0, T) where p_φ(δ) is smallest and largest along the extremal.
  std::vector<double> ExtremePhases(const Extremal& e) const {
    const auto& v = e.verification;
    std::size_t low = 0, high = 0;
    for (std::size_t i = 0; i < v.times.size(); ++i) {
      if (v.times[i] >= problem_.horizon) continue;
      if (v.states[i][7] < v.states[low][7]) low = i;
      if (v.states[i][7] > v.states[high][7]) high = i;
    }
    return {v.times[low], v.times[high]};
  }

  // Nodes of the family member shifted by δ: the periodic extension of the extremal from δ,
  // translated to (x, y)(0) = 0 and, where φ(0) is fixed, body-label shifted back to it.
  Nodes ShiftedFamilyMember(const Extremal& e, double delta) const {
    const auto& v = e.verification;
    const Eigen::Matrix<double, 10, 1> first = v.states.front(), last = v.states.back();
    std::vector<std::pair<double, Eigen::Matrix<double, 10, 1>>> samples;
    for (std::size_t i = 0; i < v.times.size(); ++i) {
      Eigen::Matrix<double, 10, 1> z = v.states[i];
      double t = v.times[i] - delta;
      if (t < 0.0) {
        t += problem_.horizon;
        z.head<5>() += last.head<5>() - first.head<5>();  // the period map: one stroke on
      }
      samples.emplace_back(t, z);
    }
    std::stable_sort(samples.begin(), samples.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<double> times;
    std::vector<Eigen::Matrix<double, 10, 1>> states;
    Eigen::Matrix<double, 10, 1> origin = samples.front().second;
    double phi0 = origin[2];
    for (const auto& eq : problem_.bc.equations()) {
      if (eq.component == 2 && eq.at_start != 0.0 && eq.at_end == 0.0)
        phi0 = eq.value / eq.at_start;
    }
    const double c = phi0 - origin[2];
    for (const auto& [t, z] : samples) {
      if (!times.empty() && t <= times.back()) continue;
      Eigen::Matrix<double, 10, 1> moved = z;
      moved[0] -= origin[0];
      moved[1] -= origin[1];
      moved[2] += c;
      moved[3] -= c;
      moved[4] -= c;
      times.push_back(t);
      states.push_back(moved);
    }
    times.front() = 0.0;
    return NodesFromTrajectory(problem_, times, states, true, stop_);
  }

  bool FarTarget() const {
    const std::optional<Eigen::Vector2d> target = TargetDisplacementOf(problem_.bc);
    return target && target->norm() > kFarTarget && !options_.extremal.verification.require_box;
  }

  // Far targets: interior-point solutions of the transcription on kFarDirectIntervals from
  // loops of 1–3 laps (both senses), the distinct ones within the energy window refined to
  // twice the grid, their costate fits shot with kFarShootingIterations.
  DirectOptions FarDirectOptions() const {
    DirectOptions direct = direct_options_;
    direct.method = DirectMethod::kIpopt;
    direct.intervals = kFarDirectIntervals;
    direct.max_iterations = kFarDirectIterations;
    direct.threads = options_.threads;  // helps the refinements, solved one at a time
    return direct;
  }

  void FarTargetDirectStage() {
    if (!FarTarget()) return;
    const DirectOptions direct = FarDirectOptions();
    const int count = static_cast<int>(std::size(kFarLoopLaps));
    std::vector<DirectSolution> solved(count);
    const auto started = Clock::now();
    core::ParallelFor(
        count, options_.threads,
        [&](int i) {
          solved[i] = SolveDirect(problem_, FarLoop(kFarLoopLaps[i], kFarDirectIntervals),
                                  Eigen::Vector3d::Zero(), direct);
          Report("far direct", count);
        },
        [&] { return stop_.stop_requested(); });
    result_.direct_seconds += std::chrono::duration<double>(Clock::now() - started).count();
    std::vector<int> order;
    for (int i = 0; i < count; ++i) {
      result_.candidates += solved[i].iterations > 0;
      Trace(fmt::format("far direct {} laps: E {:10.5f} {} ({} iterations, violation {:.1e})",
                        kFarLoopLaps[i], solved[i].energy,
                        DirectTerminationName(solved[i].termination), solved[i].iterations,
                        solved[i].constraint_violation));
      if (UsableFarSolution(solved[i])) order.push_back(i);
      result_.direct_converged += solved[i].converged;
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return solved[a].energy < solved[b].energy; });
    std::vector<Start> starts;
    std::vector<double> seen;
    for (int i : order) {
      const double e = solved[i].energy;
      if (Stopped() || static_cast<int>(starts.size()) >= options_.shoot_best ||
          e > (1.0 + options_.energy_window) * solved[order.front()].energy)
        break;
      if (std::any_of(seen.begin(), seen.end(),
                      [&](double s) { return std::abs(s - e) <= kSameDirectEnergy * s; }))
        continue;
      seen.push_back(e);
      if (std::optional<Start> start = FarStart(solved[i], kFarLoopLaps[i]))
        starts.push_back(std::move(*start));
    }
    ExtremalOptions extremal = extremal_options_;
    extremal.shooting.max_iterations =
        std::max(extremal.shooting.max_iterations, kFarShootingIterations);
    extremal.shooting.abandon_after = 0;
    ShootAll(starts, extremal);
  }

  // A far direct solution worth refining: converged, or stopped by the iteration limit close
  // to feasible, where the refinement on twice the grid goes on with the solve (measured on the
  // stroke to 2.1·(cos 2.3, sin 2.3): the −2-lap start converged in 899 of its 1000
  // iterations at 657.38 and led to the lowest extremal, 653.66; a change of the derivatives at
  // the rounding level stopped it at the limit at 688.99 with violation 2.6e-4, and without
  // it the search's best was 718.39). Its energy orders the starts like the others'.
  static constexpr double kNearlyFeasible = 1e-3;
  static bool UsableFarSolution(const DirectSolution& d) {
    return d.converged || (d.termination == DirectTermination::kMaxIterations &&
                           d.constraint_violation <= kNearlyFeasible);
  }

  // The start from one far direct solution: refined to twice the grid, the costate fitted at
  // the segments its energy needs.
  std::optional<Start> FarStart(const DirectSolution& coarse, double laps) {
    const auto started = Clock::now();
    DirectSolution fine = RefineDirect(problem_, coarse, FarDirectOptions());
    result_.direct_seconds += std::chrono::duration<double>(Clock::now() - started).count();
    const DirectSolution& path = fine.converged ? fine : coarse;
    ShootingProblem problem = problem_;
    if (options_.auto_segments)
      problem.segments = SegmentsForEnergy(path.energy, problem.horizon, problem_.segments);
    double fit = 0.0;
    Nodes nodes = EstimateShootingNodes(problem, path, &fit);
    Trace(fmt::format("far direct {} laps refined to N = {}: E {:.5f}, fit {:.3f}", laps,
                      path.q.cols() - 1, path.energy, fit));
    if (!(fit < kUsableFit) || !nodes.allFinite()) return std::nullopt;
    return Start{std::move(nodes),
                 {SearchStage::kFarDirect, -1, -1, fmt::format("far direct, {} laps", laps)},
                 path.energy};
  }

  // Far targets (docs/methods.md §M6, "Far targets"): the direct stage resolves strokes of a
  // few hundred units of energy poorly, so the search also runs at the target scaled down to
  // kEasyTargetSize and follows its best extremals by pseudo-arclength continuation as the
  // target grows back (both x(T) and y(T) scaled by λ from λ0 to 1). Measured: repeated
  // local solves in steps of 20 % stalled — these extremals are ill-conditioned
  // (σ_min/σ_max ≈ 1e-6), which the continuation's minimum-norm corrector tolerates.
  void FollowTargetHomotopy() {
    const std::optional<Eigen::Vector2d> target = TargetDisplacementOf(problem_.bc);
    if (!target || target->norm() <= kFarTarget || options_.extremal.verification.require_box)
      return;
    std::vector<SweptEquation> swept;
    for (std::size_t j = 0; j < problem_.bc.equations().size(); ++j) {
      const auto& e = problem_.bc.equations()[j];
      if (e.component <= 1 && e.at_end != 0.0 && e.at_start == 0.0)
        swept.push_back({int(j), e.value / e.at_end});
    }
    if (swept.size() != 2) return;
    const double lambda0 = kEasyTargetSize / target->norm();
    ShootingProblem easy_problem = problem_;
    for (const SweptEquation& s : swept)
      easy_problem.bc.SetValue(s.equation, s.coefficient * lambda0);
    GlobalSearchOptions nested = options_;
    nested.progress = NestedProgress("scaled target");
    const GlobalSearchResult easy = FindExtremals(easy_problem, nested);
    const std::size_t followed = std::min<std::size_t>(easy.extremals.size(), 2);
    homotopy_pieces_ = int(followed) * PiecesFrom(lambda0);
    for (std::size_t e = 0; e < followed && !Stopped(); ++e) {
      std::optional<Extremal> arrived =
          FollowScaledTarget(easy_problem, swept, lambda0, easy.extremals[e]);
      if (arrived) {
        Report("target homotopy", homotopy_pieces_, &*arrived, /*count=*/false);
        Record(std::move(*arrived),
               {SearchStage::kTargetHomotopy, int(e), -1, "continuation from a scaled target"});
      }
    }
  }

  // The pieces of growth kTargetGrowth from λ0 to 1.
  static int PiecesFrom(double lambda0) {
    int pieces = 0;
    for (double lambda = lambda0; lambda < 1.0; lambda *= kTargetGrowth) ++pieces;
    return pieces;
  }

  // The search at the scaled target reports as "<prefix>: <its stage>" with its own counts
  // but this search's converged count and best energy: its energies belong to another
  // problem (a smaller target) and would show a best far below anything this one can reach.
  std::function<void(const SearchProgress&)> NestedProgress(const std::string& prefix) {
    if (!options_.progress) return nullptr;
    return [this, prefix](const SearchProgress& inner) {
      std::lock_guard<std::mutex> lock(progress_mutex_);
      SearchProgress shown = progress_;
      shown.stage = prefix + ": " + inner.stage;
      shown.done = inner.done;
      shown.total = inner.total;
      shown.stage_eta = inner.stage_eta;
      shown.elapsed = Elapsed();
      options_.progress(shown);
    };
  }

  // An extremal's trajectory at the node times of `problem` (integrated from the nearest of
  // its own nodes).
  Nodes ResampleExtremal(const Extremal& e, const ShootingProblem& problem) const {
    const std::vector<double> times = e.structure.NodeTimes(problem.horizon);
    std::vector<Eigen::Matrix<double, 10, 1>> states;
    for (Eigen::Index k = 0; k < e.nodes.cols(); ++k) states.push_back(e.nodes.col(k));
    return NodesFromTrajectory(problem, times, states, true, stop_);
  }

  // The continuation from λ0 to 1 in pieces of growth kTargetGrowth; at the start of each
  // piece the extremal is resampled to the segments its coming energy needs (energy grows like
  // λ², segments like √E: long segments make the corrector fail).
  std::optional<Extremal> FollowScaledTarget(const ShootingProblem& easy,
                                             const std::vector<SweptEquation>& swept,
                                             double lambda0, const Extremal& start) {
    ContinuationOptions c;
    c.steps = 4;
    c.max_points = 40;
    c.threads = options_.threads;
    c.flow = extremal_options_.shooting.flow;
    // The effort per branch is bounded by work (max_points per piece), never by the clock: a
    // wall-clock budget made far targets' answers depend on the machine's load and on the
    // thread count (measured: the same target gave 310.56 and 354.67).
    c.verification = extremal_options_.verification;
    c.verify_every_point = false;
    // Its pieces need no grid, and the far-target energies of docs/methods.md §M6 were
    // measured with arclength steps only: which branch a far piece ends on is that path's.
    c.land_on_grid = false;
    Extremal current = start;
    double lambda = lambda0;
    while (lambda < 1.0 && !Stopped()) {
      const double next = std::min(1.0, lambda * kTargetGrowth);
      ShootingProblem here = easy;
      for (const SweptEquation& s : swept) here.bc.SetValue(s.equation, s.coefficient * lambda);
      here.segments = options_.auto_segments
                          ? SegmentsForEnergy(current.energy() * (next / lambda) * (next / lambda),
                                              here.horizon, problem_.segments)
                          : problem_.segments;
      try {
        current.nodes = ResampleExtremal(current, here);
      } catch (const core::NumericalError&) {
        return std::nullopt;
      }
      current.structure = ArcStructure::SingleInterior(here.segments);
      c.from = lambda;
      c.to = next;
      ContinuationResult piece;
      try {
        piece = Continue(here, swept, current, c);
      } catch (const core::InputError& e) {
        // The homotopy's own parameters (λ steps of a far target) out of range: this start
        // fails, the input was valid.
        Trace(std::string("target homotopy refused: ") + e.what());
        return std::nullopt;
      }
      Trace(fmt::format("target homotopy piece {:.3g} -> {:.3g} (K {}): {} after {} points", lambda,
                        next, here.segments, piece.message, piece.points.size()));
      Report("target homotopy", homotopy_pieces_);
      if (!piece.completed() || piece.points.empty()) return std::nullopt;
      current = std::move(piece.points.back().extremal);
      lambda = next;
    }
    Extremal arrived = SolveExtremal(problem_, current.structure, current.nodes, extremal_options_);
    Trace(fmt::format("target homotopy arrived: {} (E {:.10g})",
                      arrived.converged() ? "converged" : "not converged", arrived.energy()));
    if (!arrived.converged()) return std::nullopt;
    arrived.solve.message = "reached by continuation of a scaled target";
    return arrived;
  }

  std::vector<Start> RandomCostateStarts() {
    int count = options_.random_costate_starts;
    if (count < 0) count = LegsPeriodic(problem_.bc) ? 0 : kRandomCostateStarts;
    // Not the user seed: results must not depend on it while tier 2 is not reached.
    std::mt19937 rng(0x9e3779b9u);
    std::vector<Start> starts;
    for (int r = 0; r < count && !Stopped(); ++r) {
      try {
        starts.push_back({RandomCostateStart(problem_, rng, stop_),
                          {SearchStage::kRandomCostate, r, -1, ""},
                          0.0});
      } catch (const core::NumericalError&) {
        // The flow from this costate blew up before T: not a usable start.
      }
    }
    return starts;
  }

  // Shoots the starts in parallel (a lone start gets the threads for its segments instead),
  // with the segments chosen from each start's energy.
  void ShootAll(const std::vector<Start>& starts) { ShootAll(starts, extremal_options_); }
  void ShootAll(const std::vector<Start>& starts, ExtremalOptions extremal) {
    if (starts.empty()) return;
    const int parallel = std::max(1, std::min(options_.threads, static_cast<int>(starts.size())));
    extremal.shooting.threads = std::max(1, options_.threads / parallel);
    std::vector<Extremal> attempts(starts.size());
    std::vector<char> attempted(starts.size(), 0);  // one byte per flag (no shared words)
    const int shooting_total = StageDone("shooting") + static_cast<int>(starts.size());
    core::ParallelFor(
        static_cast<int>(starts.size()), parallel,
        [&](int i) {
          attempts[i] = ShootOne(starts[i], extremal);
          attempted[i] = 1;
          Report("shooting", shooting_total, &attempts[i]);
        },
        [&] { return stop_.stop_requested(); });
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (!attempted[i]) continue;
      Trace(fmt::format("shoot  {} {:3d} (direct E {:.5f}, K {}) -> {} E {:.8f} {}",
                        SearchStageName(starts[i].origin.stage), starts[i].origin.candidate,
                        starts[i].direct_energy, attempts[i].structure.total_segments(),
                        attempts[i].converged() ? "converged" : "failed", attempts[i].energy(),
                        attempts[i].converged() ? "" : attempts[i].solve.message));
      Record(std::move(attempts[i]), starts[i].origin);
    }
  }

  // The start's nodes from the refined direct path (when it solves), else the coarse ones.
  Nodes RefinedNodes(const Start& start) const {
    if (start.origin.stage != SearchStage::kDirect) return start.nodes;
    const DirectCandidate& c = direct_[start.origin.candidate];
    DirectOptions fine = direct_options_;
    fine.intervals = kRefinedIntervals;
    fine.abandon_after = 0;
    const DirectSolution refined =
        SolveDirect(problem_, ResampleLegPath(c.path.q.bottomRows(2), kRefinedIntervals),
                    c.path.q.col(0).head<3>(), fine);
    if (!refined.feasible) return start.nodes;
    double fit = 0.0;
    Nodes nodes = EstimateShootingNodes(problem_, refined, &fit);
    return fit < kUsableFit && nodes.allFinite() ? nodes : start.nodes;
  }

  Extremal ShootOne(const Start& given, const ExtremalOptions& extremal) const {
    Start start = given;
    if (options_.refine_direct) start.nodes = RefinedNodes(given);
    ShootingProblem problem = problem_;
    if (options_.auto_segments && start.direct_energy > 0.0) {
      problem.segments = SegmentsForEnergy(start.direct_energy, problem.horizon, problem_.segments);
    }
    // The start's nodes lie on an equal grid of their own (problem_'s segments, or already
    // those its energy asks for).
    Nodes guess = start.nodes;
    ShootingProblem given_grid = problem_;
    given_grid.segments = static_cast<int>(start.nodes.cols()) - 1;
    if (problem.segments != given_grid.segments) {
      std::vector<double> times(given_grid.segments + 1);
      std::vector<Eigen::Matrix<double, 10, 1>> states(given_grid.segments + 1);
      for (int k = 0; k <= given_grid.segments; ++k) {
        times[k] = given_grid.node_time(k);
        states[k] = start.nodes.col(k);
      }
      try {
        guess = NodesFromTrajectory(problem, times, states, true, stop_);
      } catch (const core::NumericalError&) {
        problem.segments = given_grid.segments;  // keep the fitted nodes as they are
      }
    }
    if (start.origin.stage == SearchStage::kNearSymmetric && options_.near_symmetric_homotopy) {
      return ShootByHomotopy(problem, std::move(guess), extremal);
    }
    return SolveExtremal(problem, std::move(guess), extremal);
  }

  // From the symmetric problem's family member to the actual φ offset in kHomotopySteps
  // equal steps, each solved from the last: the offset breaks the symmetry gradually, so each
  // solve starts at the right phase (measured: direct shooting at φ offsets ≈ 0.2 crawled
  // along the nearly flat phase valley until abandoned).
  Extremal ShootByHomotopy(const ShootingProblem& problem, Nodes guess,
                           const ExtremalOptions& extremal) const {
    const BoundaryConditions symmetric = *problem_.bc.NearestTimeShiftSymmetric();
    int equation = -1;
    for (std::size_t j = 0; j < symmetric.equations().size(); ++j) {
      if (symmetric.equations()[j].value != problem_.bc.equations()[j].value) equation = int(j);
    }
    if (equation < 0) return SolveExtremal(problem, std::move(guess), extremal);
    const double from = symmetric.equations()[equation].value;
    const double to = problem_.bc.equations()[equation].value;
    Extremal step;
    for (int s = 1; s <= kHomotopySteps; ++s) {
      ShootingProblem at = problem;
      at.bc.SetValue(equation, from + (to - from) * s / kHomotopySteps);
      step = SolveExtremal(at, std::move(guess), extremal);
      if (!step.converged() || s == kHomotopySteps) break;
      guess = step.nodes;
      if (guess.cols() != at.segments + 1) break;  // refined: keep its segments for the next
    }
    return step;
  }

  void Record(Extremal&& attempt, const SearchOrigin& origin) {
    ++result_.shooting_runs;
    if (attempt.converged()) {
      ++result_.converged_runs;
      const bool duplicate =
          std::any_of(extremals_.begin(), extremals_.end(),
                      [&](const Extremal& e) { return SameExtremal(e, attempt); });
      if (attempt.energy() < best_energy_ * (1.0 - kSameEnergy)) {
        best_energy_ = attempt.energy();
        result_.best_origin = origin;
        last_improvement_ = result_.candidates;
      }
      if (!duplicate) extremals_.push_back(std::move(attempt));
      return;
    }
    if (attempt.verification.only_box_unmet()) {
      const bool duplicate =
          std::any_of(result_.outside_box.begin(), result_.outside_box.end(),
                      [&](const Extremal& e) { return SameExtremal(e, attempt); });
      if (!duplicate) result_.outside_box.push_back(std::move(attempt));
      return;
    }
    if (!result_.any_attempt ||
        attempt.verification.residual < result_.best_failed.verification.residual) {
      result_.best_failed = std::move(attempt);
      result_.any_attempt = true;
    }
  }

  void Trace(const std::string& line) const {
    if (options_.trace) options_.trace(fmt::format("{:7.3f} s  {}", Elapsed(), line));
  }

  int StageDone(const char* stage) {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    return stage_done_[stage];
  }

  // One item of `stage` done (`count` false: none, only the best energy and converged count
  // updated with `shot`).
  void Report(const char* stage, int total, const Extremal* shot = nullptr, bool count = true) {
    if (!options_.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex_);
    // Counts per stage over the whole search (the stages alternate batch by batch).
    progress_.stage = stage;
    progress_.total = total;
    progress_.done = count ? ++stage_done_[stage] : stage_done_[stage];
    progress_.elapsed = Elapsed();
    progress_.stage_eta = progress_.done > 0 ? progress_.elapsed / progress_.done *
                                                   std::max(0, progress_.total - progress_.done)
                                             : -1.0;
    if (shot && shot->converged()) {
      ++progress_.converged;
      if (progress_.best_energy == 0.0 || shot->energy() < progress_.best_energy) {
        progress_.best_energy = shot->energy();
      }
    }
    options_.progress(progress_);
  }

  GlobalSearchResult Finish() {
    auto by_energy = [](const Extremal& a, const Extremal& b) { return a.energy() < b.energy(); };
    std::stable_sort(extremals_.begin(), extremals_.end(), by_energy);
    std::stable_sort(result_.outside_box.begin(), result_.outside_box.end(), by_energy);
    result_.extremals = std::move(extremals_);
    result_.any_attempt |= !result_.extremals.empty() || !result_.outside_box.empty();
    result_.seconds = Elapsed();
    return std::move(result_);
  }

  const ShootingProblem& problem_;
  const GlobalSearchOptions& options_;
  core::StopToken stop_;
  Clock::time_point started_;
  DirectOptions direct_options_;
  // The batch begun early (BeginAhead): its options with a stop token of its own, its range.
  DirectOptions ahead_options_;
  core::StopToken ahead_stop_;
  std::pair<int, int> last_ahead_{0, 0};
  ExtremalOptions extremal_options_;
  std::vector<LegMotion> motions_;
  int tier0_ = 0;
  std::vector<DirectCandidate> direct_;
  std::vector<double> shot_energies_;
  std::vector<Extremal> extremals_;
  double best_energy_ = std::numeric_limits<double>::infinity();
  int last_improvement_ = 0;
  bool random_costates_done_ = false;
  GlobalSearchResult result_;
  std::mutex progress_mutex_;
  SearchProgress progress_;
  int homotopy_pieces_ = 0;  // the far-target homotopy's continuation pieces, all branches
  std::map<std::string, int> stage_done_;  // items finished per stage
};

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

const char* SearchStageName(SearchStage stage) {
  switch (stage) {
    case SearchStage::kDirect:
      return "direct";
    case SearchStage::kRandomCostate:
      return "random costate";
    case SearchStage::kNearSymmetric:
      return "near-symmetric";
    case SearchStage::kTargetHomotopy:
      return "target homotopy";
    case SearchStage::kBox:
      return "box";
    case SearchStage::kFarDirect:
      return "far direct";
    case SearchStage::kRestState:
      return "rest state";
  }
  return "direct";
}

const char* SearchStopName(SearchStop stop) {
  switch (stop) {
    case SearchStop::kBudgetSpent:
      return "budget_spent";
    case SearchStop::kNoImprovement:
      return "no_improvement";
    case SearchStop::kBoxActive:
      return "box_active";
    case SearchStop::kRestState:
      return "rest_state";
    case SearchStop::kStopped:
      return "stopped";
  }
  return "budget_spent";
}

bool SameExtremal(const Extremal& a, const Extremal& b) {
  const double scale = std::max({std::abs(a.energy()), std::abs(b.energy()), 1e-12});
  return std::abs(a.energy() - b.energy()) <= kSameEnergy * scale;
}

namespace {

// The legs at rest (q constant, p = 0, u = 0) when that meets every boundary equation (e.g.
// a stroke back to where it started): an extremal of energy 0, hence the global minimum,
// which no direct or shooting start reaches (its costate is exactly zero). Verified like any
// other.
std::optional<GlobalSearchResult> AtRest(const ShootingProblem& problem,
                                         const GlobalSearchOptions& options) {
  Eigen::Matrix<double, 10, 1> z = Eigen::Matrix<double, 10, 1>::Zero();
  z[3] = std::numbers::pi / 2, z[4] = 3 * std::numbers::pi / 2;  // free legs: the box centre
  for (const BoundaryEquation& e : problem.bc.equations()) {
    const double weight = e.at_start + e.at_end;
    if (weight != 0.0) z[e.component] = e.value / weight;
  }
  const Nodes nodes = z.replicate(1, problem.segments + 1);
  Extremal rest = VerifyNodes(problem, nodes, options.extremal);
  if (!rest.converged()) return std::nullopt;
  GlobalSearchResult result;
  result.extremals.push_back(std::move(rest));
  result.any_attempt = true;
  result.best_origin = {SearchStage::kRestState, -1, -1, "the legs at rest"};
  result.stop = SearchStop::kRestState;
  result.stop_message =
      "the rest state meets every boundary condition: energy 0 is the global minimum";
  return result;
}

GlobalSearchResult InCanonicalFrame(const ShootingProblem& problem, const CanonicalFrame& frame,
                                    const GlobalSearchOptions& options) {
  GlobalSearch search(frame.problem, options);
  GlobalSearchResult result = search.Run();
  VerificationOptions verification = options.extremal.verification;
  verification.stop = options.stop;
  const bool cut_short = result.time_limited;
  for (auto* list : {&result.extremals, &result.outside_box}) {
    for (Extremal& e : *list) e = RotatedExtremal(e, frame.angle, problem, verification, cut_short);
  }
  if (result.any_attempt) {
    result.best_failed =
        RotatedExtremal(result.best_failed, frame.angle, problem, verification, cut_short);
  }
  return result;
}

}  // namespace

GlobalSearchResult FindExtremals(const ShootingProblem& problem,
                                 const GlobalSearchOptions& options) {
  problem.Validate();
  options.Validate();
  if (std::optional<GlobalSearchResult> rest = AtRest(problem, options)) return std::move(*rest);
  if (const std::optional<CanonicalFrame> frame = CanonicalFrameOf(problem)) {
    return InCanonicalFrame(problem, *frame, options);
  }
  GlobalSearch search(problem, options);
  return search.Run();
}

}  // namespace nauplius::shooting
