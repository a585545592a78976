#include "nauplius/shooting/io/atlas_run.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/io/json_input.h"
#include "nauplius/shooting/io/result_json.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::shooting {

namespace {

// ---- the grid and the axis names --------------------------------------------------------

struct GridEntry {
  std::string name;
  double from = 0.0, to = 0.0;
  int count = 0;
};

std::string Trimmed(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t") - begin + 1);
}

bool IsIdentifier(const std::string& name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_'))
    return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

GridEntry ParseGridEntry(const std::string& entry) {
  const auto eq = entry.find('=');
  const std::string where = "--grid entry '" + Trimmed(entry) + "'";
  if (eq == std::string::npos) throw core::InputError(where + " must be NAME=FROM:TO:COUNT");
  GridEntry g;
  g.name = Trimmed(entry.substr(0, eq));
  static const std::set<std::string> reserved = {"x",      "y", "phi", "theta1",
                                                 "theta2", "T", "pi",  "stroke"};
  if (!IsIdentifier(g.name) || reserved.count(g.name)) {
    throw core::InputError(where +
                           ": the name must be an identifier other than x, y, phi, theta1, "
                           "theta2, T, pi, stroke");
  }
  const std::string range = entry.substr(eq + 1);
  const auto c1 = range.find(':'), c2 = c1 == std::string::npos ? c1 : range.find(':', c1 + 1);
  if (c2 == std::string::npos || range.find(':', c2 + 1) != std::string::npos) {
    throw core::InputError(where + " must be NAME=FROM:TO:COUNT");
  }
  try {
    g.from = EvaluateExpression(Trimmed(range.substr(0, c1)));
    g.to = EvaluateExpression(Trimmed(range.substr(c1 + 1, c2 - c1 - 1)));
  } catch (const std::invalid_argument& e) {
    throw core::InputError(where + ": " + e.what());
  }
  const std::string count = Trimmed(range.substr(c2 + 1));
  if (count.empty() || count.size() > 5 ||
      count.find_first_not_of("0123456789") != std::string::npos || std::stoi(count) < 1 ||
      std::stoi(count) > kMaxAtlasAxisPoints) {
    throw core::InputError(
        fmt::format("{}: COUNT must be a whole number from 1 to {}", where, kMaxAtlasAxisPoints));
  }
  g.count = std::stoi(count);
  if (g.count > 1 && g.from == g.to) throw core::InputError(where + ": FROM and TO must differ");
  return g;
}

std::vector<GridEntry> ParseGrid(const std::string& text) {
  std::vector<GridEntry> entries;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!Trimmed(part).empty()) entries.push_back(ParseGridEntry(part));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (entries.size() != 2) {
    throw core::InputError("--grid needs two axes, e.g. \"X=-1:1:41, Y=-1:1:41\"");
  }
  if (entries[0].name == entries[1].name)
    throw core::InputError("--grid names the same axis twice");
  return entries;
}

// The BC text with every whole-word occurrence of the names replaced by their values.
std::string Substituted(const std::string& text, const std::map<std::string, double>& values,
                        std::map<std::string, int>* uses = nullptr) {
  std::string out;
  for (std::size_t k = 0; k < text.size();) {
    const char c = text[k];
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t end = k;
      while (end < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_'))
        ++end;
      const std::string word = text.substr(k, end - k);
      const auto it = values.find(word);
      if (it != values.end()) {
        out += fmt::format("({:.17g})", it->second);
        if (uses) ++(*uses)[word];
      } else {
        out += word;
      }
      k = end;
      continue;
    }
    out += c;
    ++k;
  }
  return out;
}

// The equation the axis moves and how: value = offset + slope·v, checked at three values.
AtlasAxis AxisOf(const ProblemRequest& request, const std::map<std::string, double>& first,
                 const GridEntry& g, const BoundaryConditions& at_first) {
  auto parsed = [&](double v) {
    std::map<std::string, double> values = first;
    values[g.name] = v;
    return BoundaryConditions::Parse(Substituted(request.bc, values));
  };
  const double v0 = first.at(g.name), v1 = v0 + 1.0, v2 = v0 + 2.0;
  const BoundaryConditions b1 = parsed(v1), b2 = parsed(v2);
  AtlasAxis axis{g.name, -1, 0.0, 1.0, g.from, g.to, g.count};
  const auto& e0 = at_first.equations();
  for (std::size_t k = 0; k < e0.size(); ++k) {
    if (b1.equations()[k].value == e0[k].value) continue;
    if (axis.equation >= 0)
      throw core::InputError("grid axis " + g.name + " moves more than one boundary equation");
    axis.equation = static_cast<int>(k);
    axis.slope = b1.equations()[k].value - e0[k].value;
    axis.offset = e0[k].value - axis.slope * v0;
    const double predicted = axis.offset + axis.slope * v2;
    if (std::abs(b2.equations()[k].value - predicted) > 1e-9 * (1.0 + std::abs(predicted))) {
      throw core::InputError("grid axis " + g.name + " must enter its boundary equation linearly");
    }
  }
  if (axis.equation < 0)
    throw core::InputError("grid axis " + g.name + " moves no boundary equation");
  return axis;
}

// ---- the log ----------------------------------------------------------------------------

std::string Checksum(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

std::string LogLine(const nlohmann::json& doc) {
  const std::string text = doc.dump();
  return text + '\t' + Checksum(text) + '\n';
}

// The JSON of a checked line, or nullopt (torn, corrupt, not JSON).
std::optional<nlohmann::json> CheckedLine(const std::string& line) {
  const auto tab = line.rfind('\t');
  if (tab == std::string::npos || line.substr(tab + 1) != Checksum(line.substr(0, tab)))
    return std::nullopt;
  try {
    return nlohmann::json::parse(line.substr(0, tab));
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

nlohmann::json Identity(const AtlasProblem& p, const AtlasSettings& s) {
  const GlobalSearchOptions& search = s.shoot.search;
  const auto& integrator = s.shoot.integrator;
  return {
      {"atlas_log", 1},
      {"bc", p.spec.bc_text},
      {"grid", {{p.x.name, p.x.from, p.x.to, p.x.count}, {p.y.name, p.y.from, p.y.to, p.y.count}}},
      {"T", p.spec.problem.horizon},
      {"box", p.spec.box},
      {"segments", p.spec.problem.segments},
      {"segments_given", s.shoot.segments_given},
      {"seed", search.seed},
      {"starts", search.starts},
      {"shoot_best", search.shoot_best},
      {"energy_window", search.energy_window},
      {"random_starts", search.random_costate_starts},
      {"rtol", integrator.rtol},
      {"atol", integrator.atol},
      {"max_iterations", s.shoot.max_iterations},
      {"tile", s.atlas.tile},
      {"check_every", s.atlas.check_spacing},
      {"rotation", s.atlas.use_rotation},
      {"max_rounds", s.atlas.max_rounds}};
}

nlohmann::json SiteJson(const AtlasSiteRecord& r, double horizon) {
  nlohmann::json doc = {
      {"site", r.site},   {"solved", r.solved}, {"source", AtlasSourceName(r.source)},
      {"label", r.label}, {"parent", r.parent}, {"reason", r.reason}};
  if (!r.solved) return doc;
  doc["arcs"] = ArcsJson(r.structure, horizon);
  doc["end_faces"] = EndFacesJson(r.structure);
  nlohmann::json nodes = nlohmann::json::array();
  for (Eigen::Index k = 0; k < r.nodes.cols(); ++k) {
    nodes.push_back(std::vector<double>(r.nodes.col(k).data(), r.nodes.col(k).data() + 10));
  }
  doc["nodes"] = std::move(nodes);
  return doc;
}

AtlasSource SourceNamed(const std::string& name) {
  if (name == "neighbour") return AtlasSource::kNeighbour;
  if (name == "improved") return AtlasSource::kImproved;
  if (name == "search") return AtlasSource::kSearch;
  throw core::InputError("unknown source '" + name + "'");
}

AtlasSiteRecord SiteFromJson(const nlohmann::json& doc, double horizon) {
  AtlasSiteRecord r;
  r.site = doc.at("site").get<int>();
  r.solved = doc.at("solved").get<bool>();
  r.source = SourceNamed(doc.at("source").get<std::string>());
  r.label = doc.at("label").get<int>();
  r.parent = doc.at("parent").get<int>();
  r.reason = doc.at("reason").get<std::string>();
  if (!r.solved) return r;
  r.structure = StructureFromJson(doc.at("arcs"), doc.at("end_faces"), horizon, "atlas.log");
  const auto& nodes = doc.at("nodes");
  if (static_cast<int>(nodes.size()) != r.structure.total_segments() + 1) {
    throw core::InputError("atlas.log: the node count does not match the arcs");
  }
  r.nodes.resize(10, Eigen::Index(nodes.size()));
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::vector<double> z = nodes[k].get<std::vector<double>>();
    if (z.size() != 10) throw core::InputError("atlas.log: a node needs 10 numbers");
    for (int c = 0; c < 10; ++c) r.nodes(c, Eigen::Index(k)) = z[std::size_t(c)];
  }
  return r;
}

nlohmann::json RecordJson(const AtlasRecord& r, double horizon) {
  nlohmann::json sites = nlohmann::json::array();
  for (const AtlasSiteRecord& s : r.sites) sites.push_back(SiteJson(s, horizon));
  return {{"kind", r.kind == AtlasRecord::Kind::kTile ? "tile" : "round"},
          {"index", r.index},
          {"sites", std::move(sites)},
          {"merges", r.merges}};
}

std::optional<AtlasRecord> RecordFromJson(const nlohmann::json& doc, double horizon) {
  try {
    AtlasRecord r;
    const std::string kind = doc.at("kind").get<std::string>();
    if (kind != "tile" && kind != "round") return std::nullopt;
    r.kind = kind == "tile" ? AtlasRecord::Kind::kTile : AtlasRecord::Kind::kRound;
    r.index = doc.at("index").get<int>();
    for (const auto& s : doc.at("sites")) r.sites.push_back(SiteFromJson(s, horizon));
    r.merges = doc.at("merges").get<std::vector<std::pair<int, int>>>();
    return r;
  } catch (const std::exception&) {  // json or input errors: an unusable record
    return std::nullopt;
  }
}

struct LogContents {
  std::vector<AtlasRecord> records;
  std::string kept;  // the identity and every usable line, as they were
  int dropped = 0;
};

[[noreturn]] void RefuseNotALog(const std::string& path) {
  throw core::InputError("'" + path +
                         "' is not an atlas log (its first line is no atlas settings line); use "
                         "another --out folder or move the file");
}

// The records of DIR/atlas.log for this identity; a log of another atlas, or a file that is
// not an atlas log, is an InputError.
LogContents ReadLog(const std::string& path, const nlohmann::json& identity, double horizon) {
  LogContents log;
  log.kept = LogLine(identity);
  if (access(path.c_str(), F_OK) != 0) return log;
  const std::string text = ReadInputFile(path, "atlas log");
  std::size_t start = 0;
  bool first = true;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    if (end == std::string::npos) {  // a torn last line
      // A torn first line is the start of this atlas's settings line, or the file is not ours.
      if (first && log.kept.compare(0, text.size() - start, text, start) != 0) RefuseNotALog(path);
      ++log.dropped;
      break;
    }
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::optional<nlohmann::json> doc = CheckedLine(line);
    if (first) {
      first = false;
      // The settings line is written whole before anything else (O_APPEND): a file whose first
      // line is not one is somebody else's, and is never overwritten.
      if (!doc || !doc->is_object() || !doc->contains("atlas_log")) RefuseNotALog(path);
      if (*doc != identity) {
        throw core::InputError("'" + path + "' belongs to another atlas (its settings: " +
                               doc->dump() + "); use another --out folder or delete it");
      }
      continue;
    }
    std::optional<AtlasRecord> record = doc ? RecordFromJson(*doc, horizon) : std::nullopt;
    if (!record) {
      ++log.dropped;
      continue;
    }
    log.records.push_back(std::move(*record));
    log.kept += line + '\n';
  }
  return log;
}

// Appends lines with O_APPEND writes (a kill leaves at most one torn line, dropped on reading).
class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : path_(path) {
    fd_ = open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw core::IoError("cannot write '" + path + "': " + std::strerror(errno));
  }
  ~LogWriter() {
    if (fd_ >= 0) close(fd_);
  }
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  void Append(const std::string& line) {
    std::size_t done = 0;
    while (done < line.size()) {
      const ssize_t n = write(fd_, line.data() + done, line.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw core::IoError("cannot write '" + path_ + "': " + std::strerror(errno));
      done += std::size_t(n);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

void MakeFolder(const std::string& dir) {
  if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    // A path that cannot name a folder is bad input (exit 2, as every subcommand's unusable
    // output path); a full disk or an I/O fault is a failure of the run.
    const int e = errno;
    const std::string message = "cannot create the folder '" + dir + "': " + std::strerror(e);
    if (e == ENOSPC || e == EIO || e == EDQUOT) throw core::IoError(message);
    throw core::InputError("--out: " + message);
  }
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw core::InputError("'" + dir + "' is not a folder");
  }
}

// ---- second order and outputs -------------------------------------------------------------

void AddSecondOrder(const AtlasProblem& p, const AtlasSettings& settings, AtlasRun& run) {
  const AtlasResult& r = run.result;
  run.second_order.assign(r.points.size(), std::nullopt);
  if (!settings.second_order) return;
  std::map<int, int> representative;  // site → its first solved point
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    if (r.points[k].solved) representative.try_emplace(r.points[k].site, int(k));
  }
  std::vector<int> points;
  for (const auto& [site, k] : representative) points.push_back(k);
  std::vector<std::optional<SecondOrder>> verdicts(points.size());
  SecondOrderOptions options;
  options.stop = settings.shoot.stop;
  core::ParallelFor(static_cast<int>(points.size()), settings.atlas.threads, [&](int n) {
    const AtlasPoint& point = r.points[std::size_t(points[std::size_t(n)])];
    verdicts[std::size_t(n)] = AnalyzeSecondOrder(
        AtlasPointProblem(p.spec.problem, p.x, p.y, point.i, point.j), point.extremal, options);
  });
  std::map<int, std::size_t> of_site;
  for (std::size_t n = 0; n < points.size(); ++n)
    of_site[r.points[std::size_t(points[n])].site] = n;
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const auto it = of_site.find(r.points[k].site);
    if (r.points[k].solved && it != of_site.end()) run.second_order[k] = verdicts[it->second];
  }
}

std::string CsvText(const AtlasProblem& p, const AtlasRun& run) {
  std::string text = fmt::format(
      "i,j,{},{},energy,converged,residual,H_drift,box_violation,source,site,label,second_order,"
      "extremal_file\n",
      p.x.name, p.y.name);
  for (std::size_t k = 0; k < run.result.points.size(); ++k) {
    const AtlasPoint& a = run.result.points[k];
    const Verification& v = a.extremal.verification;
    const char* verdict =
        run.second_order[k] ? SecondOrderVerdictName(run.second_order[k]->verdict) : "not_analyzed";
    text +=
        fmt::format("{},{},{:.17g},{:.17g},{},{},{:.3e},{:.3e},{:.3e},{},{},{},{},{}\n", a.i, a.j,
                    a.x, a.y, a.solved ? fmt::format("{:.17g}", v.energy) : "nan", a.solved ? 1 : 0,
                    v.residual, v.hamiltonian_drift, v.box_violation, AtlasSourceName(a.source),
                    a.site, a.label, verdict, a.solved ? AtlasExtremalFile(a.i, a.j) : "");
  }
  return text;
}

void WriteOutputs(const AtlasProblem& p, const AtlasSettings& settings, const AtlasRun& run,
                  const std::string& dir) {
  MakeFolder(dir + "/extremals");
  std::mutex failure;
  std::string error;
  core::ParallelFor(static_cast<int>(run.result.points.size()), 2, [&](int k) {
    const AtlasPoint& a = run.result.points[std::size_t(k)];
    if (!a.solved) return;
    ProblemSpec spec = p.spec;
    spec.problem = AtlasPointProblem(p.spec.problem, p.x, p.y, a.i, a.j);
    spec.bc_text = spec.problem.bc.ToText();
    const SecondOrder* so =
        run.second_order[std::size_t(k)] ? &*run.second_order[std::size_t(k)] : nullptr;
    WriteFileAtomically(
        dir + "/" + AtlasExtremalFile(a.i, a.j),
        ExtremalJson(spec, AtlasPointWithTrajectory(p, settings, a), true, so).dump(1) + "\n");
  });
  WriteFileAtomically(dir + "/atlas.csv", CsvText(p, run));
  WriteFileAtomically(dir + "/atlas.json", AtlasJson(p, run, dir).dump(1) + "\n");
}

}  // namespace

AtlasProblem ResolveAtlasProblem(const ProblemRequest& request, const std::string& grid_text) {
  const std::vector<GridEntry> grid = ParseGrid(grid_text);
  std::map<std::string, double> first;
  for (const GridEntry& g : grid)
    first[g.name] = AtlasAxis{g.name, 0, 0.0, 1.0, g.from, g.to, g.count}.value(0);
  std::map<std::string, int> uses;
  ProblemRequest at_first = request;
  at_first.bc = Substituted(request.bc, first, &uses);
  for (const GridEntry& g : grid) {
    if (!uses.count(g.name))
      throw core::InputError("grid axis " + g.name + " does not appear in --bc");
  }
  AtlasProblem p;
  p.spec = ResolveProblem(at_first);
  p.spec.bc_text = request.bc;
  p.grid_text = grid_text;
  p.x = AxisOf(request, first, grid[0], p.spec.problem.bc);
  p.y = AxisOf(request, first, grid[1], p.spec.problem.bc);
  if (p.x.equation == p.y.equation)
    throw core::InputError("the two grid axes move the same boundary equation");
  return p;
}

Extremal AtlasPointWithTrajectory(const AtlasProblem& problem, const AtlasSettings& settings,
                                  const AtlasPoint& point) {
  // Without the run's deadline: a known solution's verification is bounded work, and a
  // stopped run still writes whole files for the points it has.
  VerificationOptions verification =
      ShootExtremalOptions(settings.shoot, problem.spec.box).verification;
  verification.stop = core::StopToken();
  verification.threads = 1;
  return AtlasPointTrajectory(problem.spec.problem, problem.x, problem.y, point, verification);
}

std::string AtlasExtremalFile(int i, int j) {
  return fmt::format("extremals/i{:03d}_j{:03d}.json", i, j);
}

std::string AtlasRecordText(const AtlasRecord& record, double horizon) {
  return RecordJson(record, horizon).dump();
}

std::optional<AtlasRecord> AtlasRecordFromText(const std::string& text, double horizon) {
  try {
    return RecordFromJson(nlohmann::json::parse(text), horizon);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::unique_ptr<AtlasRun> RunAtlasInFolder(const AtlasProblem& problem,
                                           const AtlasSettings& settings) {
  AtlasOptions options = settings.atlas;
  options.search = settings.shoot.search;
  options.search.extremal = ShootExtremalOptions(settings.shoot, problem.spec.box);
  options.search.stop = settings.shoot.stop;
  options.stop = settings.shoot.stop;
  options.keep_trajectories = false;
  const double horizon = problem.spec.problem.horizon;
  options.encode = [horizon](const AtlasRecord& r) { return AtlasRecordText(r, horizon); };
  options.decode = [horizon](const std::string& t) { return AtlasRecordFromText(t, horizon); };
  options.Validate();
  AtlasCluster* cluster = options.cluster;
  const bool lead = !cluster || cluster->rank() == 0;
  auto run = std::make_unique<AtlasRun>();
  std::unique_ptr<LogWriter> writer;
  if (!settings.out_dir.empty()) {
    const std::string path = settings.out_dir + "/atlas.log";
    const nlohmann::json identity = Identity(problem, settings);
    if (lead) {
      MakeFolder(settings.out_dir);
      const LogContents log = ReadLog(path, identity, horizon);
      WriteFileAtomically(path, log.kept);  // the identity and the usable lines only
      run->dropped_records = log.dropped;
    }
    if (cluster) cluster->AllGather("");  // the log is clean before any rank reads it
    LogContents log = ReadLog(path, identity, horizon);
    if (cluster) cluster->AllGather("");  // every rank has read it before any appends
    run->log_records = static_cast<int>(log.records.size());
    options.resume = std::move(log.records);
    writer = std::make_unique<LogWriter>(path);
    options.record = [&writer, horizon](const AtlasRecord& r) {
      writer->Append(LogLine(RecordJson(r, horizon)));
    };
  }
  run->result = RunAtlas(problem.spec.problem, problem.x, problem.y, options);
  if (!lead) return run;
  AddSecondOrder(problem, settings, *run);
  if (!settings.out_dir.empty()) WriteOutputs(problem, settings, *run, settings.out_dir);
  return run;
}

nlohmann::json AtlasJson(const AtlasProblem& p, const AtlasRun& run, const std::string& out_dir) {
  const AtlasResult& r = run.result;
  nlohmann::json axes = nlohmann::json::array();
  for (const AtlasAxis* a : {&p.x, &p.y}) {
    axes.push_back({{"name", a->name},
                    {"equation", p.spec.problem.bc.equations()[std::size_t(a->equation)].lhs()},
                    {"from", a->from},
                    {"to", a->to},
                    {"count", a->count}});
  }
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const AtlasPoint& a = r.points[k];
    const Verification& v = a.extremal.verification;
    points.push_back({{"i", a.i},
                      {"j", a.j},
                      {"values", {a.x, a.y}},
                      {"energy", a.solved ? nlohmann::json(v.energy) : nlohmann::json(nullptr)},
                      {"converged", a.solved},
                      {"residual", v.residual},
                      {"H_drift", v.hamiltonian_drift},
                      {"box_violation", v.box_violation},
                      {"source", AtlasSourceName(a.source)},
                      {"site", a.site},
                      {"label", a.label},
                      {"reason", a.solved ? "" : a.reason},
                      {"second_order", run.second_order[k] ? SecondOrderJson(*run.second_order[k])
                                                           : nlohmann::json(nullptr)},
                      {"extremal_file", a.solved && !out_dir.empty()
                                            ? nlohmann::json(AtlasExtremalFile(a.i, a.j))
                                            : nlohmann::json(nullptr)}});
  }
  return {{"command", "atlas"},
          {"status", AtlasStatusName(r.status)},
          {"message", r.message},
          {"bc", p.spec.bc_text},
          {"grid", p.grid_text},
          {"T", p.spec.problem.horizon},
          {"box", p.spec.box},
          {"axes", std::move(axes)},
          {"rotation_reduced", r.rotation_reduced},
          {"sites", r.sites},
          {"tiles", r.tiles},
          {"tiles_resumed", r.tiles_resumed},
          {"log_records", run.log_records},
          {"dropped_records", run.dropped_records},
          {"rounds", r.rounds},
          {"searches", r.searches},
          {"neighbour_solves", r.neighbour_solves},
          {"improvements", r.improvements},
          {"seconds", r.seconds},
          {"search_seconds", r.search_seconds},
          {"continuation_seconds", r.continuation_seconds},
          {"points", std::move(points)}};
}

}  // namespace nauplius::shooting
