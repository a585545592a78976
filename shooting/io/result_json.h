// The results of `shoot` and `sweep` as the JSON documents of docs/json.md, and the dense
// trajectory table (t, z, u) behind --csv, the plots and the Python arrays. Every front end
// builds its output from these, so the command line and the Python module agree to the digit.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/search/global_search.h"
#include "nauplius/shooting/search/sweep.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// One extremal: {"converged", "energy", "residual", "H_drift", "box_violation", "q0", "qT",
// "p0", "T", "bc", "arcs", "multipliers", "nodes"?, "verification", "solve", "second_order"}
// ("second_order" null when not computed).
nlohmann::json ExtremalJson(const ProblemSpec& spec, const Extremal& extremal, bool with_nodes,
                            const SecondOrder* second_order = nullptr);
// The short form listed in "extremals": {"energy", "residual", "box_violation", "q0", "p0",
// "converged", "arcs", "second_order"}.
nlohmann::json ExtremalSummaryJson(const ProblemSpec& spec, const Extremal& extremal,
                                   const SecondOrder* second_order = nullptr);
// The verdict of docs/methods.md §M8: {"test", "verdict", "reason", "first_conjugate_time",
// "conjugate_times", "margin", "variations", "quotiented", "symmetries", "corank",
// "sigma_min_at_T", "asymmetry"}.
nlohmann::json SecondOrderJson(const SecondOrder& second_order);

// The arcs of an extremal: [{"kind", "face"?, "t0", "t1"}, ...].
nlohmann::json ArcsJson(const Extremal& extremal, double horizon);
nlohmann::json ArcsJson(const ArcStructure& structure, double horizon);
// The legs pinned to a face at an end without a boundary arc there: [{"at": "0"|"T", "face"}].
nlohmann::json EndFacesJson(const Extremal& extremal);
nlohmann::json EndFacesJson(const ArcStructure& structure);

// What a `shoot` run found. `best` may be null (nothing usable: status "no_start").
// The outcome of a shoot run (docs/json.md, "status").
enum class ShootStatus {
  kConverged,     // a verified extremal (the best found, even if the deadline cut the run short)
  kNotConverged,  // attempts, none verified
  kOutsideBox,    // verified extremals, none inside the box (with --box)
  kNoStart,       // the global search found no usable start
  kStopped,       // the deadline or a signal ended the run before any verified extremal
  kNoLocalMin,    // with --require-local-min: verified extremals, none certified a local minimum
};
const char* ShootStatusName(ShootStatus status);  // "converged", "not_converged", ...

struct ShootReport {
  const Extremal* best = nullptr;
  std::vector<const Extremal*> extremals;      // distinct converged ones, lowest first
  const GlobalSearchResult* search = nullptr;  // null for a local solve from a guess
  unsigned seed = 1;
  ShootStatus status = ShootStatus::kNotConverged;
  bool cut_short = false;  // the deadline or a signal ended the run (whatever its status)
  std::string reason;      // one line
  // Second-order verdicts (docs/methods.md §M8) of `best` and of each of `extremals`.
  std::map<const Extremal*, SecondOrder> second_order;
  const SecondOrder* SecondOrderOf(const Extremal* extremal) const;
};
nlohmann::json ShootJson(const ProblemSpec& spec, const ShootReport& report);
// The box stage's candidates (`search.box_candidates`, docs/json.md).
nlohmann::json BoxCandidatesJson(const GlobalSearchResult& found);

// The report of a global search (status from what it found: converged, outside_box,
// not_converged, no_start, stopped) and of a local solve from a guess. The results must
// outlive the report, which points into them.
ShootReport SearchReport(const GlobalSearchResult& found, unsigned seed);
ShootReport LocalSolveReport(const Extremal& extremal);

// A sweep: {"vary", "bc", "method", "points", "folds", "branch_points", "jumps", "completed",
// "status", "reason", ...}.
// Grid points carry their "second_order" verdict and the document the "verdict_events".
nlohmann::json SweepJson(const ProblemSpec& spec, const std::string& vary,
                         const std::string& method, const SweepOutcome& outcome, int probe_every);

// Rows of a trajectory table are at least this far apart (relative to max(1, T)).
inline constexpr double kMinRowSpacing = 1e-9;

// The verification's samples (every integrator step and 32 samples per segment), one row per
// time, increasing by at least kMinRowSpacing·max(1, T), the last at T: t, z (10 values), u1,
// u2, arc. Uneven in t — resample before taking differences.
struct TrajectoryTable {
  std::vector<std::string> header;  // t,x,y,phi,theta1,theta2,px,...,ptheta2,u1,u2,arc
  std::vector<std::vector<double>> rows;
};
TrajectoryTable Trajectory(const Extremal& extremal);

}  // namespace nauplius::shooting
