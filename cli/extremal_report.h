// Output of verified extremals: the JSON objects of CLI.md (`shoot`, `sweep`), a readable
// summary, the trajectory CSV (t, q, p, u) and the gnuplot figure in the layout of the paper's
// figures (xy path, φ(t), θ-plane with the box and the singular lines S1, S2, θ1(t), θ2(t)).
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "nauplius/cli/problem_options.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::cli {

// {"converged", "energy", "residual", "H_drift", "box_violation", "q0", "qT", "p0", "T",
//  "bc", "nodes"?, "verification", "solve"}.
nlohmann::json ExtremalJson(const ResolvedProblem& problem, const shooting::Extremal& extremal,
                            bool with_nodes);

// A few lines for people.
void PrintExtremal(std::ostream& out, const ResolvedProblem& problem,
                   const shooting::Extremal& extremal);

// The verification's dense trajectory as CSV. Throws std::invalid_argument if unwritable.
void WriteTrajectoryCsv(const std::string& path, const shooting::Extremal& extremal);

// Runs gnuplot (pngcairo for .png, svg for .svg). Throws std::invalid_argument for another
// extension or when gnuplot fails.
void PlotExtremal(const std::string& path, const ResolvedProblem& problem,
                  const shooting::Extremal& extremal);

}  // namespace nauplius::cli
