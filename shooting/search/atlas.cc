#include "nauplius/shooting/search/atlas.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <set>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/search/canonical_frame.h"

namespace nauplius::shooting {

double AtlasAxis::value(int i) const {
  if (count <= 1) return from;
  return (from * (count - 1 - i) + to * i) / (count - 1);
}

const char* AtlasSourceName(AtlasSource source) {
  switch (source) {
    case AtlasSource::kSearch:
      return "search";
    case AtlasSource::kNeighbour:
      return "neighbour";
    case AtlasSource::kImproved:
      return "improved";
  }
  return "?";
}

const char* AtlasStatusName(AtlasStatus status) {
  switch (status) {
    case AtlasStatus::kCompleted:
      return "completed";
    case AtlasStatus::kIncomplete:
      return "incomplete";
    case AtlasStatus::kStopped:
      return "stopped";
  }
  return "?";
}

void AtlasOptions::Validate() const {
  search.Validate();
  if (tile < 1 || tile > kMaxAtlasAxisPoints) {
    throw core::InputError(
        fmt::format("the tile size must be 1 to {}, got {}", kMaxAtlasAxisPoints, tile));
  }
  if (threads < 1 || threads > core::kMaxThreads) {
    throw core::InputError(
        fmt::format("--threads must be 1 to {}, got {}", core::kMaxThreads, threads));
  }
  if (cluster && (!encode || !decode))
    throw core::InputError("an atlas cluster needs encode and decode");
  if (max_rounds < 0 || max_rounds > kMaxAtlasRounds) {
    throw core::InputError(
        fmt::format("--max-rounds must be 0 to {}, got {}", kMaxAtlasRounds, max_rounds));
  }
  if (check_spacing < 0 || check_spacing > kMaxAtlasAxisPoints) {
    throw core::InputError(
        fmt::format("--check-every must be 0 to {}, got {}", kMaxAtlasAxisPoints, check_spacing));
  }
}

ShootingProblem AtlasPointProblem(const ShootingProblem& problem, const AtlasAxis& x,
                                  const AtlasAxis& y, int i, int j) {
  ShootingProblem p = problem;
  p.bc.SetValue(x.equation, x.equation_value(i));
  p.bc.SetValue(y.equation, y.equation_value(j));
  return p;
}

namespace {

// Adds the seconds of its lifetime to a shared total (threads add concurrently).
class Stopwatch {
 public:
  explicit Stopwatch(std::atomic<double>& total)
      : total_(total), started_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    double old = total_.load();
    while (!total_.compare_exchange_weak(old, old + s)) {
    }
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  std::atomic<double>& total_;
  std::chrono::steady_clock::time_point started_;
};

// A replacement must be lower by this (relative): ties keep what is there.
constexpr double kLower = 1e-9;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Points one continuation between neighbours may take (its steps adapt; a branch that needs
// more is not followed there).
constexpr int kContinuationPoints = 60;

void ValidateAxes(const ShootingProblem& problem, const AtlasAxis& x, const AtlasAxis& y) {
  const int equations = static_cast<int>(problem.bc.equations().size());
  for (const AtlasAxis* a : {&x, &y}) {
    if (a->count < 1 || a->count > kMaxAtlasAxisPoints) {
      throw core::InputError(fmt::format("grid axis {} needs 1 to {} points, got {}", a->name,
                                         kMaxAtlasAxisPoints, a->count));
    }
    if (!std::isfinite(a->from) || !std::isfinite(a->to) || (a->count > 1 && a->from == a->to)) {
      throw core::InputError("grid axis " + a->name + " needs finite, different ends");
    }
    if (a->equation < 0 || a->equation >= equations) {
      throw core::InputError("grid axis " + a->name + " names no boundary equation");
    }
  }
  if (x.equation == y.equation)
    throw core::InputError("the two grid axes move the same boundary equation");
}

struct Site {
  ShootingProblem problem;
  Eigen::Vector2d coordinate = Eigen::Vector2d::Zero();
  std::vector<int> neighbours;
  bool check = false;  // on the tile's check lattice: the global search checks it too
};

// Whether a site at tile-local index `local` (along one axis) is on the check lattice.
bool OnCheckLattice(int local, int spacing) { return spacing > 0 && local % spacing == 0; }

struct SiteState {
  std::optional<Extremal> extremal;  // converged and verified
  AtlasSource source = AtlasSource::kSearch;
  int label = -1, parent = -1;
  int changed_round = -1;  // 0: the tile stage, k: round k
  std::string reason = "not solved";
  bool probe = false;  // reached past a fold: the global search checks it (as in sweeps)
  double energy() const { return extremal ? extremal->energy() : kInfinity; }
};

// The sites, which point each grid point shows (and by which rotation), and the tiles.
struct Layout {
  std::vector<Site> sites;
  std::vector<int> point_site;
  std::vector<double> point_angle;
  std::vector<std::vector<int>> tiles;
  bool rotation = false;
};

Layout GridLayout(const ShootingProblem& base, const AtlasAxis& x, const AtlasAxis& y, int tile,
                  int check_spacing) {
  Layout layout;
  const int nx = x.count, ny = y.count, tiles_x = (nx + tile - 1) / tile;
  layout.tiles.resize(std::size_t(tiles_x * ((ny + tile - 1) / tile)));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      Site site{AtlasPointProblem(base, x, y, i, j), Eigen::Vector2d(x.value(i), y.value(j)), {}};
      if (i > 0) site.neighbours.push_back(j * nx + i - 1);
      if (i + 1 < nx) site.neighbours.push_back(j * nx + i + 1);
      if (j > 0) site.neighbours.push_back((j - 1) * nx + i);
      if (j + 1 < ny) site.neighbours.push_back((j + 1) * nx + i);
      site.check =
          OnCheckLattice(i % tile, check_spacing) && OnCheckLattice(j % tile, check_spacing);
      layout.tiles[std::size_t((j / tile) * tiles_x + i / tile)].push_back(j * nx + i);
      layout.sites.push_back(std::move(site));
      layout.point_site.push_back(j * nx + i);
      layout.point_angle.push_back(0.0);
    }
  }
  return layout;
}

// One site per distinct distance when the axes are the target x(T), y(T) of a problem with
// the canonical frame; nullopt otherwise.
std::optional<Layout> RotationLayout(const ShootingProblem& base, const AtlasAxis& x,
                                     const AtlasAxis& y, int tile, int check_spacing) {
  const auto& eqs = base.bc.equations();
  const BoundaryEquation &ex = eqs[std::size_t(x.equation)], &ey = eqs[std::size_t(y.equation)];
  if (ex.component + ey.component != 1 || ex.component * ey.component != 0) return std::nullopt;
  if (ex.at_start != 0.0 || ey.at_start != 0.0) return std::nullopt;
  std::map<double, std::pair<ShootingProblem, std::vector<int>>> by_distance;
  Layout layout;
  bool any_frame = false;
  for (int j = 0; j < y.count; ++j) {
    for (int i = 0; i < x.count; ++i) {
      const ShootingProblem p = AtlasPointProblem(base, x, y, i, j);
      const std::optional<CanonicalFrame> frame = CanonicalFrameOf(p);
      double distance = 0.0;
      if (frame) {
        any_frame = true;
        const BoundaryEquation& e =
            frame->problem.bc.equations()[std::size_t(ex.component == 0 ? x.equation : y.equation)];
        distance = e.value / e.at_end;
      } else if (x.equation_value(i) != 0.0 || y.equation_value(j) != 0.0) {
        return std::nullopt;  // not of the canonical form
      }
      auto [it, inserted] =
          by_distance.try_emplace(distance, frame ? frame->problem : p, std::vector<int>{});
      it->second.second.push_back(j * x.count + i);
      layout.point_angle.push_back(frame ? frame->angle : 0.0);
    }
  }
  if (!any_frame) return std::nullopt;
  layout.rotation = true;
  layout.point_site.resize(std::size_t(x.count * y.count));
  const int run = tile;
  for (auto& [distance, entry] : by_distance) {
    const int s = static_cast<int>(layout.sites.size());
    Site site{std::move(entry.first), Eigen::Vector2d(distance, 0.0), {}};
    if (s > 0) site.neighbours.push_back(s - 1);
    if (s + 1 < static_cast<int>(by_distance.size())) site.neighbours.push_back(s + 1);
    site.check = OnCheckLattice(s % run, check_spacing);
    for (int point : entry.second) layout.point_site[std::size_t(point)] = s;
    if (s % run == 0) layout.tiles.emplace_back();
    layout.tiles.back().push_back(s);
    layout.sites.push_back(std::move(site));
  }
  return layout;
}

class Atlas {
 public:
  Atlas(const ShootingProblem& problem, const AtlasAxis& x, const AtlasAxis& y,
        const AtlasOptions& options)
      : problem_(problem), x_(x), y_(y), options_(options) {
    std::optional<Layout> rotated;
    if (options.use_rotation)
      rotated = RotationLayout(problem, x, y, options.tile, options.check_spacing);
    layout_ = rotated ? std::move(*rotated)
                      : GridLayout(problem, x, y, options.tile, options.check_spacing);
    states_.resize(layout_.sites.size());
    labels_.resize(layout_.sites.size());
    for (std::size_t s = 0; s < labels_.size(); ++s) labels_[s] = static_cast<int>(s);
    local_ = options.search.extremal;
    local_.shooting.threads = 1;
    local_.set_stop(options.stop);
    search_ = options.search;
    search_.threads = 1;
    search_.stop = options.stop;
    search_.progress = nullptr;
    search_.trace = nullptr;
  }

  AtlasResult Run() {
    started_ = std::chrono::steady_clock::now();
    AtlasResult result;
    const int last_round = Resume(result);
    SolveTiles(result);
    // On a cluster every rank takes part in the rounds (their exchanges are collective).
    if (options_.cluster || !options_.stop.stop_requested()) RunRounds(last_round, result);
    if (options_.cluster && options_.cluster->rank() != 0) {
      result.worker = true;
      result.seconds = Seconds();
      return result;
    }
    Assemble(result);
    result.seconds = Seconds();
    result.search_seconds = search_seconds_.load();
    result.continuation_seconds = continuation_seconds_.load();
    return result;
  }

 private:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

  // ---- resuming -------------------------------------------------------------------------

  std::optional<Extremal> Reverified(const AtlasSiteRecord& r) const {
    if (!r.solved) return std::nullopt;
    if (r.site < 0 || r.site >= static_cast<int>(layout_.sites.size())) return std::nullopt;
    ShootingProblem sized = layout_.sites[std::size_t(r.site)].problem;
    sized.segments = r.structure.total_segments();
    Extremal e = VerifyNodes(sized, r.structure, r.nodes, local_);
    if (!e.converged()) return std::nullopt;
    return Kept(std::move(e));
  }

  // A site's or point's extremal as the atlas holds it (options_.keep_trajectories).
  Extremal Kept(Extremal e) const {
    if (!options_.keep_trajectories) e.verification.DropTrajectory();
    return e;
  }

  // Applies a record's sites; false when one of them does not verify again (or is not ours).
  bool Apply(const AtlasRecord& record, int round) {
    std::vector<std::optional<Extremal>> verified(record.sites.size());
    core::ParallelFor(static_cast<int>(record.sites.size()), options_.threads, [&](int k) {
      verified[std::size_t(k)] = Reverified(record.sites[std::size_t(k)]);
    });
    for (std::size_t k = 0; k < record.sites.size(); ++k) {
      const AtlasSiteRecord& r = record.sites[k];
      if (r.site < 0 || r.site >= static_cast<int>(states_.size())) return false;
      if (r.solved && !verified[k]) return false;
    }
    for (std::size_t k = 0; k < record.sites.size(); ++k) {
      const AtlasSiteRecord& r = record.sites[k];
      SiteState& s = states_[std::size_t(r.site)];
      s.extremal = std::move(verified[k]);
      s.source = r.source, s.label = r.label, s.parent = r.parent, s.reason = r.reason;
      s.changed_round = round;
    }
    return true;
  }

  // The earlier run's tiles and rounds; returns the last round applied (0: none).
  int Resume(AtlasResult& result) {
    tile_done_.assign(layout_.tiles.size(), false);
    bool all_tiles_intact = true;
    for (const AtlasRecord& r : options_.resume) {
      if (r.kind != AtlasRecord::Kind::kTile) continue;
      if (r.index < 0 || r.index >= static_cast<int>(layout_.tiles.size()) ||
          tile_done_[std::size_t(r.index)])
        continue;
      if (Apply(r, 0)) {
        tile_done_[std::size_t(r.index)] = true;
        ++result.tiles_resumed;
      } else {
        all_tiles_intact = false;
      }
    }
    for (bool done : tile_done_) all_tiles_intact = all_tiles_intact && done;
    if (!all_tiles_intact) return 0;  // rounds are computed again after the missing tiles
    int last = 0;
    for (const AtlasRecord& r : options_.resume) {
      if (r.kind != AtlasRecord::Kind::kRound || r.index != last + 1) continue;
      if (!Apply(r, r.index)) break;
      for (const auto& [a, b] : r.merges) Merge(a, b);
      last = r.index;
      if (r.sites.empty()) {
        rounds_finished_ = true;
        break;
      }
    }
    return last;
  }

  // ---- tiles ----------------------------------------------------------------------------

  // The extremal at `site` by continuation from a neighbour's (the axis they differ on moved
  // from the neighbour's value to the site's; pseudo-arclength, so the branch is followed and
  // not jumped), or nullopt when the branch does not reach it (a fold, a failure). The rest
  // state (p = 0) has no branch to follow. *turned: the branch passed a fold or a branch
  // point on the way (the point reached may then lie on an upper branch).
  std::optional<Extremal> ContinueTo(int site, int from_site, const SiteState& from,
                                     bool* turned = nullptr) const {
    if (!from.extremal || !(from.extremal->energy() > 0.0)) return std::nullopt;
    const Site& to = layout_.sites[std::size_t(site)];
    const Site& start = layout_.sites[std::size_t(from_site)];
    int equation = -1;
    for (int e : {x_.equation, y_.equation}) {
      if (to.problem.bc.equations()[std::size_t(e)].value ==
          start.problem.bc.equations()[std::size_t(e)].value)
        continue;
      if (equation >= 0) return std::nullopt;  // not neighbours along one axis
      equation = e;
    }
    if (equation < 0) return std::nullopt;
    const Stopwatch watch(continuation_seconds_);
    ContinuationOptions c;
    c.from = start.problem.bc.equations()[std::size_t(equation)].value;
    c.to = to.problem.bc.equations()[std::size_t(equation)].value;
    c.steps = 1;
    c.max_points = kContinuationPoints;
    c.threads = 1;
    c.flow = local_.shooting.flow;
    c.verification = local_.verification;
    c.verify_every_point = false;
    const ContinuationResult r = Continue(to.problem, equation, *from.extremal, c);
    if (turned) *turned = !r.folds.empty() || !r.branch_points.empty();
    // The last grid value is from + (to − from), which may miss `to` by an ulp: the point is
    // verified again on the site's own problem.
    for (const ContinuationPoint& p : r.grid) {
      if (std::abs(p.value - c.to) > 1e-12 * (1.0 + std::abs(c.to)) || p.extremal.nodes.cols() == 0)
        continue;
      ShootingProblem sized = to.problem;
      sized.segments = p.extremal.structure.total_segments();
      Extremal e = VerifyNodes(sized, p.extremal.structure, p.extremal.nodes, local_);
      if (e.converged()) return e;
    }
    return std::nullopt;
  }

  SiteState Search(int site, int& searches) const {
    ++searches;
    const Stopwatch watch(search_seconds_);
    SiteState state;
    const GlobalSearchResult found =
        FindExtremals(layout_.sites[std::size_t(site)].problem, search_);
    if (!found.extremals.empty()) {
      state.extremal = Kept(found.extremals.front());
      state.label = site;
      state.reason.clear();
    } else {
      state.reason = "the global search found no converged extremal (" + found.stop_message + ")";
    }
    return state;
  }

  // From the solved neighbours in the tile (the one that reached it first, then the others).
  std::optional<SiteState> FromNeighbours(int site, int first,
                                          const std::map<int, SiteState>& solved,
                                          int& solves) const {
    std::vector<int> order;
    if (first >= 0) order.push_back(first);
    for (int n : layout_.sites[std::size_t(site)].neighbours) {
      if (n != first) order.push_back(n);
    }
    for (int n : order) {
      const auto it = solved.find(n);
      if (it == solved.end() || !it->second.extremal) continue;
      ++solves;
      bool turned = false;
      std::optional<Extremal> continued = ContinueTo(site, n, it->second, &turned);
      if (!continued) continue;
      SiteState state;
      state.extremal = Kept(std::move(*continued));
      state.source = AtlasSource::kNeighbour;
      state.label = it->second.label;
      state.parent = n;
      state.reason.clear();
      state.probe = turned;
      return state;
    }
    return std::nullopt;
  }

  struct TileOutcome {
    std::map<int, SiteState> sites;
    int searches = 0, solves = 0;
    bool complete = false;
  };

  // The tile's site nearest its centroid, then breadth first.
  TileOutcome SolveTile(int t) const {
    const std::vector<int>& members = layout_.tiles[std::size_t(t)];
    const std::set<int> in_tile(members.begin(), members.end());
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int s : members) centre += layout_.sites[std::size_t(s)].coordinate;
    centre /= double(members.size());
    int seed = members.front();
    for (int s : members) {
      if ((layout_.sites[std::size_t(s)].coordinate - centre).norm() <
          (layout_.sites[std::size_t(seed)].coordinate - centre).norm() - 1e-12)
        seed = s;
    }
    TileOutcome out;
    std::deque<std::pair<int, int>> queue = {{seed, -1}};
    std::set<int> queued = {seed};
    while (!queue.empty()) {
      if (options_.stop.stop_requested()) return out;
      const auto [site, first] = queue.front();
      queue.pop_front();
      std::optional<SiteState> state;
      if (site != seed) state = FromNeighbours(site, first, out.sites, out.solves);
      if (state && (state->probe || layout_.sites[std::size_t(site)].check)) {
        SiteState searched = Search(site, out.searches);
        if (searched.energy() < state->energy() * (1.0 - kLower)) state = std::move(searched);
      }
      if (!state) state = Search(site, out.searches);
      state->changed_round = 0;
      out.sites[site] = std::move(*state);
      for (int n : layout_.sites[std::size_t(site)].neighbours) {
        if (in_tile.count(n) && queued.insert(n).second) queue.emplace_back(n, site);
      }
    }
    out.complete = !options_.stop.stop_requested();
    return out;
  }

  static AtlasSiteRecord RecordOf(int site, const SiteState& s) {
    AtlasSiteRecord r;
    r.site = site;
    r.solved = s.extremal.has_value();
    if (s.extremal) r.structure = s.extremal->structure, r.nodes = s.extremal->nodes;
    r.source = s.source, r.label = s.label, r.parent = s.parent, r.reason = s.reason;
    return r;
  }

  void Report(const char* stage, int done, int total) {
    if (!options_.progress) return;
    AtlasProgress p;
    p.stage = stage, p.done = done, p.total = total;
    p.sites = static_cast<int>(states_.size());
    for (const SiteState& s : states_) p.solved_sites += s.extremal.has_value();
    p.seconds = Seconds();
    if (done > done_at_start_) p.eta_seconds = p.seconds / (done - done_at_start_) * (total - done);
    options_.progress(p);
  }

  AtlasRecord TileRecord(int tile, const TileOutcome& outcome) const {
    AtlasRecord record{AtlasRecord::Kind::kTile, tile, {}, {}};
    for (const auto& [site, state] : outcome.sites) record.sites.push_back(RecordOf(site, state));
    return record;
  }

  // The tile's centroid (in axis values, or distance).
  Eigen::Vector2d Centroid(int tile) const {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int s : layout_.tiles[std::size_t(tile)]) c += layout_.sites[std::size_t(s)].coordinate;
    return c / double(layout_.tiles[std::size_t(tile)].size());
  }

  void SolveTiles(AtlasResult& result) {
    std::vector<int> todo;
    for (std::size_t t = 0; t < layout_.tiles.size(); ++t) {
      if (!tile_done_[t]) todo.push_back(static_cast<int>(t));
    }
    // Farthest targets first: their searches take longest, and a long tile last would leave
    // the other threads idle. (Tiles are independent: the order changes no result.)
    std::stable_sort(todo.begin(), todo.end(),
                     [&](int a, int b) { return Centroid(a).norm() > Centroid(b).norm(); });
    int done = static_cast<int>(layout_.tiles.size() - todo.size());
    done_at_start_ = done;
    Report("tiles", done, static_cast<int>(layout_.tiles.size()));
    if (options_.cluster) return SolveTilesOnCluster(todo, done, result);
    std::mutex mutex;
    core::ParallelFor(
        static_cast<int>(todo.size()), options_.threads,
        [&](int k) {
          TileOutcome outcome = SolveTile(todo[std::size_t(k)]);
          std::lock_guard<std::mutex> lock(mutex);
          result.searches += outcome.searches;
          result.neighbour_solves += outcome.solves;
          const AtlasRecord record = TileRecord(todo[std::size_t(k)], outcome);
          for (auto& [site, state] : outcome.sites) states_[std::size_t(site)] = std::move(state);
          if (!outcome.complete) return;  // cut short: not logged, redone on resume
          tile_done_[std::size_t(todo[std::size_t(k)])] = true;
          if (options_.record) options_.record(record);
          Report("tiles", ++done, static_cast<int>(layout_.tiles.size()));
        },
        [&] { return options_.stop.stop_requested(); });
  }

  // Each rank's threads take tiles from the cluster's counter and log them; then every rank's
  // records go to all, and the ranks apply them in tile order (verified again, as on resume).
  void SolveTilesOnCluster(const std::vector<int>& todo, int done, AtlasResult& result) {
    AtlasCluster& cluster = *options_.cluster;
    std::mutex mutex;
    std::string mine;
    int searches = 0, solves = 0;
    core::ParallelFor(options_.threads, options_.threads, [&](int) {
      for (;;) {
        int k = 0;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (options_.stop.stop_requested()) return;
          k = cluster.NextTask() - task_base_;
        }
        if (k >= static_cast<int>(todo.size())) return;
        const TileOutcome outcome = SolveTile(todo[std::size_t(k)]);
        std::lock_guard<std::mutex> lock(mutex);
        searches += outcome.searches, solves += outcome.solves;
        if (!outcome.complete) return;
        const AtlasRecord record = TileRecord(todo[std::size_t(k)], outcome);
        if (options_.record) options_.record(record);
        mine += options_.encode(record) + '\n';
        Report("tiles", ++done, static_cast<int>(layout_.tiles.size()));
      }
    });
    // Every worker thread of every rank drew exactly one value past the end.
    task_base_ += static_cast<int>(todo.size()) + cluster.size() * options_.threads;
    const std::vector<std::string> all =
        cluster.AllGather(fmt::format("{} {}\n", searches, solves) + mine);
    std::vector<AtlasRecord> records;
    for (const std::string& text : all) {
      std::size_t start = text.find('\n') + 1;
      int s = 0, n = 0;
      std::sscanf(text.c_str(), "%d %d", &s, &n);
      result.searches += s, result.neighbour_solves += n;
      while (start < text.size()) {
        const std::size_t end = text.find('\n', start);
        std::optional<AtlasRecord> r = options_.decode(text.substr(start, end - start));
        if (!r) throw core::NumericalError("an atlas rank sent a record that does not decode");
        records.push_back(std::move(*r));
        start = end + 1;
      }
    }
    std::sort(records.begin(), records.end(),
              [](const AtlasRecord& a, const AtlasRecord& b) { return a.index < b.index; });
    for (const AtlasRecord& r : records) {
      if (!Apply(r, 0))
        throw core::NumericalError(
            fmt::format("tile {} from another rank does not verify here", r.index));
      tile_done_[std::size_t(r.index)] = true;
    }
  }

  // ---- rounds ---------------------------------------------------------------------------

  int Label(int site) const {
    int l = states_[std::size_t(site)].label;
    if (l < 0) return -1;
    while (labels_[std::size_t(l)] != l) l = labels_[std::size_t(l)];
    return l;
  }
  void Merge(int a, int b) {
    auto root = [&](int l) {
      while (labels_[std::size_t(l)] != l) l = labels_[std::size_t(l)];
      return l;
    };
    if (a < 0 || b < 0 || a >= int(labels_.size()) || b >= int(labels_.size())) return;
    const int ra = root(a), rb = root(b);
    if (ra != rb) labels_[std::size_t(std::max(ra, rb))] = std::min(ra, rb);
  }

  // Edges (from → to) worth a solve in round k: `from` changed in round k − 1 and `to` is on
  // another branch or has no solution; grouped by the (ordered) pair of branches.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> RoundEdges(int round) const {
    std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> groups;
    for (std::size_t a = 0; a < states_.size(); ++a) {
      const SiteState& from = states_[a];
      if (!from.extremal || from.changed_round != round - 1) continue;
      for (int b : layout_.sites[a].neighbours) {
        const SiteState& to = states_[std::size_t(b)];
        const bool open = !to.extremal;
        // Both directions: which branch is lower at `to` is not told by the energies of
        // two different sites (measured: r = 0.5523 kept 51.67 beside a neighbour at 52.13
        // whose branch gives 51.20 there).
        if (!open && Label(int(a)) == Label(b)) continue;
        groups[{Label(int(a)), open ? -1 - b : Label(b)}].emplace_back(int(a), b);
      }
    }
    return groups;
  }

  struct Improvement {
    int site = 0;
    SiteState state;
  };

  // One branch pair's edges in order; the first solve that lands on the target's own energy
  // shows the two branches meet there (merged, the rest skipped).
  void TryEdges(const std::vector<std::pair<int, int>>& edges, int round,
                std::vector<Improvement>& improved, bool& same, int& solves) const {
    for (const auto& [a, b] : edges) {
      if (options_.stop.stop_requested()) return;
      const SiteState& from = states_[std::size_t(a)];
      const SiteState& to = states_[std::size_t(b)];
      ++solves;
      std::optional<Extremal> continued = ContinueTo(b, a, from);
      if (!continued) continue;
      Extremal& e = *continued;
      if (to.extremal && std::abs(e.energy() - to.energy()) <= kSameEnergy * to.energy()) {
        same = true;
        return;
      }
      if (to.extremal && !(e.energy() < to.energy() * (1.0 - kLower))) continue;
      SiteState s;
      s.extremal = Kept(std::move(e));
      s.source = AtlasSource::kImproved, s.label = from.label, s.parent = a;
      s.changed_round = round;
      s.reason.clear();
      improved.push_back({b, std::move(s)});
    }
  }

  // What one round found: improvements by site, the branch pairs that meet, the solves.
  struct RoundOutcome {
    std::vector<Improvement> improved;
    std::vector<std::pair<int, int>> merges;
    int solves = 0;
    bool stopped = false;
  };

  using RoundTask = const std::pair<const std::pair<int, int>, std::vector<std::pair<int, int>>>*;

  // The round's tasks: all of them, or on a cluster those this rank draws from the counter.
  RoundOutcome RunTasks(const std::vector<RoundTask>& tasks, int round) {
    const int count = static_cast<int>(tasks.size());
    std::vector<std::vector<Improvement>> improved(tasks.size());
    std::vector<char> same(tasks.size(), 0), taken(tasks.size(), 0);
    std::vector<int> solves(tasks.size(), 0);
    auto run = [&](int k) {
      bool s = false;
      TryEdges(tasks[std::size_t(k)]->second, round, improved[std::size_t(k)], s,
               solves[std::size_t(k)]);
      same[std::size_t(k)] = s;
      taken[std::size_t(k)] = 1;
    };
    if (!options_.cluster) {
      core::ParallelFor(count, options_.threads, run);
    } else {
      std::mutex mutex;
      core::ParallelFor(options_.threads, options_.threads, [&](int) {
        for (;;) {
          int k = 0;
          {
            std::lock_guard<std::mutex> lock(mutex);
            k = options_.cluster->NextTask() - task_base_;
          }
          if (k >= count) return;
          run(k);
        }
      });
      task_base_ += count + options_.cluster->size() * options_.threads;
    }
    std::vector<int> mine;
    for (int k = 0; k < count; ++k) {
      if (taken[std::size_t(k)]) mine.push_back(k);
    }
    RoundOutcome out;
    out.stopped = options_.stop.stop_requested();
    for (int k : mine) {
      out.solves += solves[std::size_t(k)];
      for (Improvement& i : improved[std::size_t(k)]) out.improved.push_back(std::move(i));
      const auto [la, lb] = tasks[std::size_t(k)]->first;
      if (same[std::size_t(k)] && lb >= 0) out.merges.emplace_back(la, lb);
    }
    return out;
  }

  // Every rank's outcome on every rank: improvements cross as records and are verified again.
  RoundOutcome Exchanged(const RoundOutcome& mine, int round) const {
    AtlasRecord record{AtlasRecord::Kind::kRound, round, {}, mine.merges};
    for (const Improvement& i : mine.improved) record.sites.push_back(RecordOf(i.site, i.state));
    const std::vector<std::string> all = options_.cluster->AllGather(
        fmt::format("{} {}\n", mine.solves, mine.stopped ? 1 : 0) + options_.encode(record));
    RoundOutcome out;
    for (const std::string& text : all) {
      int solves = 0, stopped = 0;
      std::sscanf(text.c_str(), "%d %d", &solves, &stopped);
      out.solves += solves;
      out.stopped = out.stopped || stopped != 0;
      std::optional<AtlasRecord> r = options_.decode(text.substr(text.find('\n') + 1));
      if (!r) throw core::NumericalError("an atlas rank sent a round that does not decode");
      for (const auto& m : r->merges) out.merges.push_back(m);
      for (const AtlasSiteRecord& site : r->sites) {
        std::optional<Extremal> e = Reverified(site);
        if (!e)
          throw core::NumericalError(fmt::format(
              "round {}: site {} from another rank does not verify here", round, site.site));
        SiteState state;
        state.extremal = std::move(e);
        state.source = site.source, state.label = site.label, state.parent = site.parent;
        state.changed_round = round;
        state.reason.clear();
        out.improved.push_back({site.site, std::move(state)});
      }
    }
    return out;
  }

  void RunRounds(int last_round, AtlasResult& result) {
    result.rounds = last_round;
    if (rounds_finished_) return;
    for (int round = last_round + 1; round <= options_.max_rounds; ++round) {
      const auto groups = RoundEdges(round);
      std::vector<RoundTask> tasks;
      for (const auto& g : groups) tasks.push_back(&g);
      RoundOutcome outcome = RunTasks(tasks, round);
      if (options_.cluster) outcome = Exchanged(outcome, round);
      if (outcome.stopped) return;  // an incomplete round is not logged
      result.neighbour_solves += outcome.solves;
      AtlasRecord record{AtlasRecord::Kind::kRound, round, {}, outcome.merges};
      std::sort(record.merges.begin(), record.merges.end());
      std::map<int, SiteState> best;  // the lowest per site, whichever branch pair found it
      for (Improvement& i : outcome.improved) {
        auto it = best.find(i.site);
        // The lowest; among equal energies the lowest parent: independent of task order.
        if (it == best.end() || i.state.energy() < it->second.energy() ||
            (i.state.energy() == it->second.energy() && i.state.parent < it->second.parent)) {
          best[i.site] = std::move(i.state);
        }
      }
      for (auto& [site, state] : best) {
        record.sites.push_back(RecordOf(site, state));
        states_[std::size_t(site)] = std::move(state);
        ++result.improvements;
      }
      for (const auto& [a, b] : record.merges) Merge(a, b);
      result.rounds = round;
      const bool lead = !options_.cluster || options_.cluster->rank() == 0;
      if (options_.record && lead) options_.record(record);
      Report("rounds", round, round + (record.sites.empty() ? 0 : 1));
      if (record.sites.empty()) return;
    }
  }

  // ---- the points -----------------------------------------------------------------------

  void Assemble(AtlasResult& result) {
    result.nx = x_.count, result.ny = y_.count;
    result.rotation_reduced = layout_.rotation;
    result.sites = static_cast<int>(layout_.sites.size());
    result.tiles = static_cast<int>(layout_.tiles.size());
    result.points.resize(std::size_t(x_.count * y_.count));
    const bool stopped = options_.stop.stop_requested();
    core::ParallelFor(static_cast<int>(result.points.size()), options_.threads, [&](int k) {
      AtlasPoint& p = result.points[std::size_t(k)];
      p.i = k % x_.count, p.j = k / x_.count;
      p.x = x_.value(p.i), p.y = y_.value(p.j);
      p.site = layout_.point_site[std::size_t(k)];
      const SiteState& s = states_[std::size_t(p.site)];
      p.source = s.source, p.label = s.label, p.reason = s.reason;
      if (!s.extremal) return;
      p.extremal = layout_.rotation
                       ? RotatedExtremal(*s.extremal, layout_.point_angle[std::size_t(k)],
                                         AtlasPointProblem(problem_, x_, y_, p.i, p.j),
                                         local_.verification, stopped)
                       : *s.extremal;
      if (!options_.keep_trajectories) p.extremal.verification.DropTrajectory();
      p.solved = p.extremal.converged();
      if (!p.solved) p.reason = "the rotated extremal does not verify at this point";
    });
    int unsolved = 0;
    for (const AtlasPoint& p : result.points) unsolved += !p.solved;
    result.status = stopped        ? AtlasStatus::kStopped
                    : unsolved > 0 ? AtlasStatus::kIncomplete
                                   : AtlasStatus::kCompleted;
    result.message = stopped        ? std::string("stopped: ") + options_.stop.reason()
                     : unsolved > 0 ? fmt::format("{} of {} points without a converged extremal",
                                                  unsolved, result.points.size())
                                    : fmt::format("every point converged ({} sites, {} rounds)",
                                                  result.sites, result.rounds);
  }

  const ShootingProblem& problem_;
  const AtlasAxis& x_;
  const AtlasAxis& y_;
  const AtlasOptions& options_;
  Layout layout_;
  std::vector<SiteState> states_;
  std::vector<int> labels_;  // union-find over branch labels (site indices of searches)
  std::vector<bool> tile_done_;
  bool rounds_finished_ = false;
  int task_base_ = 0;  // the cluster counter's value where the current phase's tasks start
  int done_at_start_ = 0;
  ExtremalOptions local_;
  GlobalSearchOptions search_;
  std::chrono::steady_clock::time_point started_;
  mutable std::atomic<double> search_seconds_{0.0}, continuation_seconds_{0.0};
};

}  // namespace

Extremal AtlasPointTrajectory(const ShootingProblem& problem, const AtlasAxis& x,
                              const AtlasAxis& y, const AtlasPoint& point,
                              const VerificationOptions& verification) {
  Extremal e = point.extremal;
  if (!e.verification.states.empty() || e.nodes.cols() == 0) return e;
  ShootingProblem sized = AtlasPointProblem(problem, x, y, point.i, point.j);
  sized.segments = e.structure.total_segments();
  e.verification = VerifyExtremal(sized, e.structure, e.nodes, verification);
  return e;
}

AtlasResult RunAtlas(const ShootingProblem& problem, const AtlasAxis& x, const AtlasAxis& y,
                     const AtlasOptions& options) {
  problem.Validate();
  options.Validate();
  ValidateAxes(problem, x, y);
  Atlas atlas(problem, x, y, options);
  return atlas.Run();
}

}  // namespace nauplius::shooting
