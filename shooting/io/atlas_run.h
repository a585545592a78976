// `nauplius atlas` as every front end runs it (docs/cli.md "atlas", docs/methods.md §M9): a
// boundary-condition text whose values name the two grid axes ("x(T)=X, y(T)=Y, ..."), the
// grid ("X=-1:1:41, Y=-1:1:41"), the search settings of `shoot`, and an output folder that
// makes the run resumable: every finished tile and round is appended to DIR/atlas.log as one
// checksummed line, so a killed run started again with the same command continues where it
// stopped (a torn or corrupt line is dropped and its work redone). The map is written as
// DIR/atlas.json, DIR/atlas.csv and one extremal file per point.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/io/shoot_run.h"
#include "nauplius/shooting/search/atlas.h"

namespace nauplius::shooting {

struct AtlasProblem {
  ProblemSpec spec;  // the BCs at the grid's first point; bc_text keeps the axis names
  AtlasAxis x, y;
  std::string grid_text;
};

// request.bc holds the axis names as values. Throws core::InputError: a malformed grid ("NAME=
// FROM:TO:COUNT" twice), a name that is not an identifier or is a word of the BC grammar, a name
// absent from the BC text or moving more or less than one equation, or not linearly.
AtlasProblem ResolveAtlasProblem(const ProblemRequest& request, const std::string& grid_text);

struct AtlasSettings {
  ShootSettings shoot;  // integrator, search (seed, starts, ...), stop; threads in atlas
  AtlasOptions atlas;   // tile, threads, rounds, rotation, progress, cluster (the rest set here)
  bool second_order = false;  // verdicts per site (docs/methods.md §M8), shown on every point
  std::string out_dir;        // "" : no log and no files
};

struct AtlasRun {
  AtlasResult result;
  std::vector<std::optional<SecondOrder>> second_order;  // per point, when asked for
  int log_records = 0;                                   // records read back from DIR/atlas.log
  int dropped_records = 0;                               // torn, corrupt or unusable lines dropped
};

// Runs the atlas, resuming from DIR/atlas.log when it holds this atlas (a log of another
// atlas is an InputError naming what differs), and writes the outputs into DIR. With a
// cluster, rank 0 cleans the log before the others read it, every rank appends its own tiles,
// and only rank 0 runs the rounds and writes the outputs (result.worker on the others).
std::unique_ptr<AtlasRun> RunAtlasInFolder(const AtlasProblem& problem,
                                           const AtlasSettings& settings);

// {"command": "atlas", "status", "message", "bc", "grid", "axes", "rotation_reduced", "sites",
//  "tiles", "tiles_resumed", "rounds", "searches", "neighbour_solves", "improvements",
//  "seconds", "points": [{"i", "j", X, Y, "energy", "converged", "residual", "H_drift",
//  "box_violation", "source", "site", "label", "reason", "second_order", "extremal_file"}]}
nlohmann::json AtlasJson(const AtlasProblem& problem, const AtlasRun& run,
                         const std::string& out_dir);

// A record as one line of text (the log's JSON, no newline) and back (nullopt: malformed).
std::string AtlasRecordText(const AtlasRecord& record, double horizon);
std::optional<AtlasRecord> AtlasRecordFromText(const std::string& text, double horizon);

// A point of the run with its dense trajectory, which the run does not keep (its memory would
// grow with the map): verified again on the point's problem as the run verified it.
Extremal AtlasPointWithTrajectory(const AtlasProblem& problem, const AtlasSettings& settings,
                                  const AtlasPoint& point);

// The file of point (i, j) inside DIR ("extremals/i003_j017.json").
std::string AtlasExtremalFile(int i, int j);

}  // namespace nauplius::shooting
