// The problem a `shoot` or `sweep` run solves: --case NAME (examples/NAME.json) or --bc TEXT,
// with --T, --box/--no-box and --nodes (CLI.md).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::cli {

struct ProblemOptions {
  std::string case_name, bc, horizon;
  std::optional<bool> box;
  int segments = shooting::kDefaultSegments;
};

struct ResolvedProblem {
  shooting::ShootingProblem problem;
  bool box = false;
  std::string name;  // case name, or empty
  std::string bc_text;
  std::optional<double> paper_energy, peer_energy;
};

void AddProblemOptions(CLI::App& command, ProblemOptions& options);

// Throws std::invalid_argument: neither or both of --case and --bc, unknown case, bad BC
// text, T ≤ 0, --nodes < 1.
ResolvedProblem ResolveProblem(const ProblemOptions& options);

// Directory of the case files: $NAUPLIUS_EXAMPLES, else the source tree's examples/.
std::string ExamplesDirectory();

}  // namespace nauplius::cli
