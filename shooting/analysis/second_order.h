// Is a normal extremal a local minimum? The second-order verdict of docs/methods.md §M8:
// conjugate times of the fixed-endpoint problem from the Jacobi fields δq(0) = 0, propagated
// as a re-orthonormalized Lagrangian subspace (M8.2), then — when no conjugate time lies in
// (0, T] — the reduced second variation Q(δq(0), δq(T)) of (M8.3) on the tangent space of the
// boundary conditions (M8.4), with the exact symmetry directions quotiented out, and its
// smallest eigenvalue (M8.5). Extremals with boundary arcs or legs pinned at an end (the box,
// docs/box.md) are analyzed on the critical cone of (M8.7): δθ_i ≡ 0 on every boundary arc of
// leg i, δθ_i = 0 at an end whose multiplier is positive.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// Which second-order test the boundary conditions call for (§M8).
enum class SecondOrderTest {
  kConjugate,  // q(0) and q(T) fixed: conjugate times alone
  kFocal,      // free or partly free ends, none coupled
  kPeriodic,   // some component of q(T) coupled to q(0) (strokes, φ(T) = φ(0))
};
enum class SecondOrderVerdict { kLocalMin, kNotMin, kDegenerate, kNotAnalyzed };
const char* SecondOrderTestName(SecondOrderTest test);           // "conjugate", "focal", ...
const char* SecondOrderVerdictName(SecondOrderVerdict verdict);  // "local_min", "not_min", ...

// (M8.5): |margin| within max(this, kMarginErrorFactor × asymmetry) is `degenerate`. The
// asymmetry of Q measures its numerical error (exactly symmetric in exact arithmetic).
inline constexpr double kMarginTolerance = 1e-9;
inline constexpr double kMarginErrorFactor = 100.0;
inline constexpr double kDoubleConjugateSigma = 1e-6;  // σ_min dip without a sign change
// σ_min of the orthonormal q-block below this is rounding (the basis is accurate to ~1e-12):
// sign changes of f are counted only once σ_min has risen above it after t = 0.
inline constexpr double kResolvedSigma = 1e-9;
inline constexpr double kZeroModeTolerance = 1e-6;  // a symmetry direction in ker Q
inline constexpr double kGeneratorInV = 1e-7;       // a symmetry generator satisfies (M8.4)
// A direction of δp(0) is a trivial-field candidate when σ of ∂q(t)/∂p(0) over one time unit is
// below this (relative); it is confirmed when the field's δq stays below kTrivialFieldDrift.
inline constexpr double kTrivialFieldSigma = 1e-13;
inline constexpr double kTrivialFieldDrift = 1e-4;

struct SecondOrderOptions {
  double rtol = 1e-12;
  double atol = 1e-14;
  int substeps_per_segment = 8;
  // Conjugate times are looked for on (0, max(T, scan_horizon)]; the verdict uses (0, T].
  double scan_horizon = 0.0;
  // Shooting segments of the scan integrated in parallel (1 ≤ threads ≤ core::kMaxThreads).
  int threads = 2;
  core::StopToken stop;
};

// Conjugate times of the fixed-endpoint problem along the extremal (M8.2).
struct ConjugateScan {
  bool integrated = false;
  std::string message;                             // integration failure, if any
  std::vector<double> times;                       // sign changes of f, located to ~1e-11
  std::vector<double> double_suspects;             // σ_min dips below kDoubleConjugateSigma
  std::vector<double> sample_times, f, sigma_min;  // the scan itself, for plots
  double sigma_min_at_end = 0.0;                   // σ_min of the orthonormal q-block at T
  // Trivial Jacobi fields (δq ≡ 0, δp an abnormal covector): their number k (the corank of
  // the endpoint map), p-parts at 0 and T (5 × k), and how far their δq strayed from 0.
  int trivial = 0;
  Eigen::MatrixXd trivial_start = Eigen::MatrixXd(5, 0), trivial_end = Eigen::MatrixXd(5, 0);
  double trivial_drift = 0.0;
  // Φ over each shooting segment of [0, T] (products of the sub-steps), for (M8.3).
  std::vector<Eigen::Matrix<double, 10, 10>> segment_stms;
};

struct SecondOrder {
  SecondOrderTest test = SecondOrderTest::kConjugate;
  // (M8.7) for extremals with the box: boundary arcs on which δθ_i ≡ 0, and ends where
  // δθ_i = 0 because the endpoint multiplier is positive.
  int held_arcs = 0;
  int held_ends = 0;
  SecondOrderVerdict verdict = SecondOrderVerdict::kNotAnalyzed;
  std::string reason;
  std::optional<double> first_conjugate_time;
  ConjugateScan scan;
  int variations = 0;                          // dim V of (M8.4)
  int quotiented = 0;                          // symmetry directions removed from V
  std::vector<std::string> symmetries;         // generators taking part in them
  std::optional<double> margin;                // (M8.5) when V minus symmetries is not {0}
  double margin_tolerance = kMarginTolerance;  // what |margin| must exceed for a sign
  double asymmetry = 0.0;                      // |Q − Qᵀ| / |Q| on the ends Jacobi fields join
  bool form_computed = false;
  Eigen::MatrixXd basis;  // orthonormal basis of V (10 × variations), (a, b) per column
  Eigen::MatrixXd form;   // Q of (M8.3) in that basis
};

SecondOrder AnalyzeSecondOrder(const ShootingProblem& problem, const Extremal& extremal,
                               const SecondOrderOptions& options = {});

// Where the box holds the Jacobi fields of a multi-arc extremal (M8.7): the node that starts
// each boundary arc inside (0, T) with its leg (δθ_leg = 0 there, δp_θleg jumps freely), and
// the leg of a boundary arc that ends the horizon (−1: none). Empty for one interior arc.
struct HeldLegs {
  std::vector<std::pair<int, int>> entries;  // (node, leg)
  int final_leg = -1;
  static HeldLegs Of(const ArcStructure& structure);
};

// The pieces, for tests and `nauplius analyze`. nodes: a verified extremal of `structure`
// (node k at structure.NodeTimes()[k]); on boundary arcs the flow of that arc's Hamiltonian.
ConjugateScan ScanConjugateTimes(const ShootingProblem& problem, const Nodes& nodes,
                                 const SecondOrderOptions& options);
ConjugateScan ScanConjugateTimes(const ShootingProblem& problem, const ArcStructure& structure,
                                 const Nodes& nodes, const SecondOrderOptions& options);
// Q·(a, b) of (M8.3) for each column (a, b) of `ends` (10 × m; ends that Jacobi fields can
// join), from the segment matrices Φ_k of consecutive segments; trivial_start: the p-parts of
// the trivial fields at 0 (5 × k), gauged out; held: the junction rows of (M8.7). NaN when
// the block system is singular.
Eigen::MatrixXd SecondVariationResponse(
    const std::vector<Eigen::Matrix<double, 10, 10>>& segment_stms,
    const Eigen::MatrixXd& trivial_start, const Eigen::MatrixXd& ends, const HeldLegs& held = {});

}  // namespace nauplius::shooting
