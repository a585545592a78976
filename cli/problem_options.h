// The problem a `shoot` or `sweep` run solves: --case NAME (examples/NAME.json) or --bc TEXT,
// with --T, --box/--no-box and --nodes (docs/cli.md). The library resolves them
// (shooting/io/problem_spec.h).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::cli {

struct ProblemOptions {
  std::string case_name, bc;
  std::optional<std::string> horizon;
  std::optional<bool> box;
  bool bc_given = false, case_given = false, segments_given = false;
  int segments = shooting::kDefaultSegments;
  std::string examples;  // --examples DIR
};

void AddProblemOptions(CLI::App& command, ProblemOptions& options);

// Throws core::InputError: neither or both of --case and --bc, an empty --bc, an unknown case,
// bad BC text, a bad --T or --nodes.
shooting::ProblemSpec ResolveProblem(const ProblemOptions& options);
// The library's request for the same options (no checks; ResolveProblem checks).
shooting::ProblemRequest ProblemRequestOf(const ProblemOptions& options);

// The global search's options of `shoot` and `atlas`: --starts, --shoot-best, --energy-window,
// --random-starts, --seed, --threads (defaults: global_search.h).
void AddSearchOptions(CLI::App& command, shooting::GlobalSearchOptions& search);

}  // namespace nauplius::cli
