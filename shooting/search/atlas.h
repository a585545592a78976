// An energy atlas (docs/methods.md §M9): the lowest verified extremal found at every point of
// a grid over the values of two boundary equations (e.g. the target x(T), y(T)), by
// continuation between neighbours rather than one cold search per point.
//
// The grid's problems become sites: one per grid point, or — when the BCs leave the rotation
// of the plane (canonical_frame.h) and the axes are x(T) and y(T) — one per distinct distance
// |(x(T), y(T))|, solved once in the canonical frame and rotated onto each of its points. Sites
// are cut into tiles (squares of the grid, runs of the distances); each tile is solved alone:
// the global search at its central site, then breadth-first, each site from an already solved
// neighbour (a linear predictor along straight lines), the global search where no neighbour's
// solution converges. Tiles do not depend on each other, so they run on threads or ranks in
// any order with the same result. Then rounds: across the edges between different branches
// (labels: the search a site's solution descends from), each site is solved from its lower
// neighbour, and a lower verified extremal replaces it; a round sees only the previous
// round's state (deterministic), the next one only the edges whose lower end changed. Every
// point of the result is verified on its own problem, like `shoot`.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::shooting {

inline constexpr int kMaxAtlasAxisPoints = 1001;
inline constexpr int kDefaultAtlasTile = 8;
inline constexpr int kDefaultAtlasCheckSpacing = 2;
inline constexpr int kMaxAtlasRounds = 1000;

// One grid axis: the value v_i (i = 0..count−1) moves BC equation `equation` to
// offset + slope·v_i.
struct AtlasAxis {
  std::string name;  // as the user wrote it ("X")
  int equation = 0;
  double offset = 0.0, slope = 1.0;
  double from = 0.0, to = 1.0;
  int count = 2;
  // (from·(count−1−i) + to·i)/(count−1): exactly −v_{count−1−i} when from = −to, so mirror
  // images of a symmetric grid are exact.
  double value(int i) const;
  double equation_value(int i) const { return offset + slope * value(i); }
};

enum class AtlasSource {
  kSearch,     // the global search at this site (a tile's seed, or where no neighbour converged)
  kNeighbour,  // a local solve from a neighbour of its tile
  kImproved,   // a round: a lower extremal from a neighbour on another branch
};
const char* AtlasSourceName(AtlasSource source);  // "search", "neighbour", "improved"

// A site's solution as it is logged (records for resuming): nodes and structure, re-verified
// when read back.
struct AtlasSiteRecord {
  int site = 0;
  bool solved = false;
  ArcStructure structure;
  Nodes nodes;
  AtlasSource source = AtlasSource::kSearch;
  int label = -1, parent = -1;
  std::string reason;  // when not solved
};

// What one finished tile (kind kTile, index = tile) or round (kRound, index = round ≥ 1)
// changed. A round with no sites is the last one.
struct AtlasRecord {
  enum class Kind { kTile, kRound };
  Kind kind = Kind::kTile;
  int index = 0;
  std::vector<AtlasSiteRecord> sites;
  std::vector<std::pair<int, int>> merges;  // rounds: branch labels found to meet
};

struct AtlasProgress {
  const char* stage = "tiles";  // "tiles", "rounds", "points"
  int done = 0, total = 0;
  int solved_sites = 0, sites = 0;
  double seconds = 0.0, eta_seconds = -1.0;  // −1: unknown
};

// Several processes sharing one atlas (MPI ranks: cli/atlas_mpi_main.cc). Every rank runs
// RunAtlas with the same problem and options. Tiles come from one shared counter (a dynamic
// queue: whoever is free takes the next tile), and every rank sends its tiles' records, as
// text, to all; rank 0 verifies each received site again on its problem (as when resuming,
// so the map equals a one-process map bit for bit), then runs the rounds and the points alone.
class AtlasCluster {
 public:
  virtual ~AtlasCluster() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // 0, 1, 2, ... across all ranks and their threads (each value handed out once).
  virtual int NextTask() = 0;
  // Collective: every rank's text, in rank order, on every rank.
  virtual std::vector<std::string> AllGather(const std::string& mine) = 0;
};

struct AtlasOptions {
  GlobalSearchOptions search;    // seeds and fallbacks; search.extremal for the neighbour solves
  int tile = kDefaultAtlasTile;  // tile edge in grid points (runs of `tile` distances)
  // The check lattice: sites whose tile-local indices are multiples of it (along each axis)
  // are solved by the global search too, and the lower verified extremal kept; 0: none.
  int check_spacing = kDefaultAtlasCheckSpacing;
  int threads = 2;  // tiles and rounds in parallel (each solve on one thread)
  int max_rounds = 100;
  bool use_rotation = true;  // one site per distance when the BCs allow it
  // false: sites and points keep their nodes and verification numbers but not the dense
  // trajectory, whose memory grows with the map (AtlasPointTrajectory brings one back).
  bool keep_trajectories = true;
  core::StopToken stop;
  std::function<void(const AtlasProgress&)> progress;
  // Called once per finished tile and round, from one thread at a time, in a deterministic
  // order of content (not of time): the resumable log.
  std::function<void(const AtlasRecord&)> record;
  // Records of an earlier run of the same atlas: their tiles are not solved again (a site
  // that does not verify again makes its tile redone), then rounds continue after the last.
  std::vector<AtlasRecord> resume;
  // With several processes: the cluster, and how records cross between them (the log's
  // format: shooting/io/atlas_run.h). Ranks other than 0 return after the tiles.
  AtlasCluster* cluster = nullptr;
  std::function<std::string(const AtlasRecord&)> encode;
  std::function<std::optional<AtlasRecord>(const std::string&)> decode;

  // Throws core::InputError for values out of range.
  void Validate() const;
};

struct AtlasPoint {
  int i = 0, j = 0;  // indices on the X and Y axes
  double x = 0.0, y = 0.0;
  int site = 0;
  bool solved = false;  // a converged, verified extremal (else `reason`)
  Extremal extremal;    // verified on this point's own problem
  AtlasSource source = AtlasSource::kSearch;
  int label = -1;
  std::string reason;
};

enum class AtlasStatus {
  kCompleted,   // every point has a converged extremal
  kIncomplete,  // some points have none (their reason says why)
  kStopped,     // deadline or cancellation (the points so far are kept)
};
const char* AtlasStatusName(AtlasStatus status);  // "completed", "incomplete", "stopped"

struct AtlasResult {
  std::vector<AtlasPoint> points;  // row-major: points[j·nx + i]
  int nx = 0, ny = 0;
  AtlasStatus status = AtlasStatus::kCompleted;
  std::string message;
  bool rotation_reduced = false;  // one site per distance
  bool worker = false;            // a rank other than 0 of a cluster: only its tiles
  int sites = 0, tiles = 0, tiles_resumed = 0, rounds = 0;
  int searches = 0, neighbour_solves = 0, improvements = 0;
  double seconds = 0.0;
  // Where the time goes (summed over threads): global searches, neighbour continuations.
  double search_seconds = 0.0, continuation_seconds = 0.0;
};

// `problem` at grid point (i, j): the axes' equations set to their values there.
ShootingProblem AtlasPointProblem(const ShootingProblem& problem, const AtlasAxis& x,
                                  const AtlasAxis& y, int i, int j);

// The point's extremal with its dense trajectory: verified again on the point's own problem
// (the same verification that produced its numbers, so they come out the same).
Extremal AtlasPointTrajectory(const ShootingProblem& problem, const AtlasAxis& x,
                              const AtlasAxis& y, const AtlasPoint& point,
                              const VerificationOptions& verification);

// `problem` with any values on the two axes' equations (they are set per point). Throws
// core::InputError for invalid axes or options.
AtlasResult RunAtlas(const ShootingProblem& problem, const AtlasAxis& x, const AtlasAxis& y,
                     const AtlasOptions& options);

}  // namespace nauplius::shooting
