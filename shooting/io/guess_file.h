// `shoot --guess FILE` (docs/cli.md "Guesses"): a starting point for a local solve, read from
//   - the JSON of an earlier `shoot` (its nodes and arcs, else q0 and p0);
//   - a CSV trajectory with costates (header t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,
//     ptheta2; extra columns such as u1,u2 from `shoot --csv` are ignored): each node is
//     integrated from the nearest row, so rows coarser than the nodes still give good nodes;
//   - a one-row CSV: the initial point, integrated forward;
//   - a direct-method solution without costates (t, x, y, phi, theta1, theta2, optionally u1,
//     u2, as Bocop or Ipopt write it): costates fitted along the path as in the global search.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

struct Guess {
  ArcStructure structure;  // from a JSON with boundary arcs; else one interior arc
  Nodes nodes;             // 10 × (structure.total_segments() + 1)
  std::string kind;        // "json nodes", "json q0/p0", "csv trajectory", "csv initial point",
                           // "csv without costates"
};

// Which nodes a shoot JSON's nodes become: always problem.segments of them (re-fitted by
// integrating from the nearest saved node), or — when the saved nodes lie on an equal grid
// t_k = kT/K — those K + 1 nodes exactly (`shoot --guess` without --nodes: re-fitting a
// perturbed guess onto another grid integrates across its errors; measured on the elastica
// from a 1e-3 perturbation: 13 iterations from 20 re-fitted nodes, see benchmarks/peers).
enum class GuessGrid { kProblemSegments, kSavedWhenEqual };

// The guess for `problem` (problem.segments nodes unless the JSON carries arcs, or `grid`
// keeps its own). Throws core::InputError naming the file and the problem (unreadable,
// malformed, missing keys or columns, wrong sizes, bad times) and core::NumericalError when
// integrating it fails.
Guess ReadGuess(const std::string& path, const ShootingProblem& problem,
                GuessGrid grid = GuessGrid::kProblemSegments);
// The same from text already read ("where" names it in messages).
Guess ParseGuess(const std::string& text, const std::string& where, const ShootingProblem& problem,
                 GuessGrid grid = GuessGrid::kProblemSegments);

// The structure of "arcs" (kinds, faces, segments, t0) and "end_faces" as ArcsJson and
// EndFacesJson (result_json.h) write them. Throws core::InputError naming `where`.
ArcStructure StructureFromJson(const nlohmann::json& arcs, const nlohmann::json& end_faces,
                               double horizon, const std::string& where);

}  // namespace nauplius::shooting
