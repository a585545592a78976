// `nauplius atlas` (docs/cli.md "atlas"): its options and its run, shared by the `nauplius`
// program and the MPI program `nauplius-atlas` (cli/atlas_mpi_main.cc), which passes its
// cluster of ranks.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "nauplius/cli/command_support.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/shooting/search/atlas.h"

namespace nauplius::cli {

struct AtlasCommandOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  shooting::GlobalSearchOptions search;
  std::string grid;
  std::optional<std::string> out, plot;
  int tile = shooting::kDefaultAtlasTile, check_every = shooting::kDefaultAtlasCheckSpacing,
      max_rounds = 100, max_iterations = 100;
  bool no_rotation = false, second_order = false;
  double max_seconds = kDefaultSweepSeconds;
};

// Adds every atlas option to `command`.
void AddAtlasOptions(CLI::App& command, AtlasCommandOptions& options);

// Runs the atlas and reports it (rank 0 only, with a cluster); returns the exit status.
// Throws core::InputError for bad input.
int RunAtlasCommand(const AtlasCommandOptions& options, shooting::AtlasCluster* cluster);

}  // namespace nauplius::cli
