#include "nauplius/shooting/io/guess_file.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/json_input.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/search/direct_transcription.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

const std::vector<std::string> kStateColumns = {"t", "x", "y", "phi", "theta1", "theta2"};
const std::vector<std::string> kCostateColumns = {"px", "py", "pphi", "ptheta1", "ptheta2"};

Eigen::VectorXd Numbers(const nlohmann::json& array, std::size_t size, const std::string& what) {
  if (!array.is_array() || array.size() != size) {
    throw core::InputError(what + " must be an array of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    if (!array[i].is_number()) throw core::InputError(what + " must contain numbers");
    v[Eigen::Index(i)] = array[i].get<double>();
    if (!std::isfinite(v[Eigen::Index(i)])) throw core::InputError(what + " must be finite");
  }
  return v;
}

// A structure from the "arcs" of a shoot JSON (kinds, faces, segments, t0/t1).
ArcStructure ArcsFromJson(const nlohmann::json& arcs, double horizon, const std::string& where) {
  ArcStructure s;
  s.arcs.clear();
  for (const auto& arc : arcs) {
    Arc a;
    const std::string kind = arc.at("kind").get<std::string>();
    if (kind == "boundary") {
      a.kind = ArcKind::kBoundary;
      a.face = ParseFace(arc.at("face").get<std::string>());
    } else if (kind != "interior") {
      throw core::InputError(where + ": arc kind must be 'interior' or 'boundary', got '" + kind +
                             "'");
    }
    a.segments = arc.at("segments").get<int>();
    if (a.segments < 1 || a.segments > kMaxSegments) {
      throw core::InputError(
          fmt::format("{}: every arc needs 1 to {} segments", where, kMaxSegments));
    }
    if (!s.arcs.empty()) s.junctions.push_back(arc.at("t0").get<double>());
    s.arcs.push_back(a);
  }
  s.Validate(horizon);
  // The limit of docs/guarantees.md is on the whole extremal, not per arc.
  if (s.total_segments() > kMaxSegments) {
    throw core::InputError(fmt::format("{}: the arcs have {} segments in all, more than {}", where,
                                       s.total_segments(), kMaxSegments));
  }
  return s;
}

std::vector<EndFace> EndFacesFromJson(const nlohmann::json& faces, const std::string& where) {
  std::vector<EndFace> out;
  for (const auto& f : faces) {
    const std::string at = f.at("at").get<std::string>();
    if (at != "0" && at != "T")
      throw core::InputError(where + ": end_faces 'at' must be \"0\" or \"T\"");
    out.push_back({at == "T", ParseFace(f.at("face").get<std::string>())});
  }
  if (out.size() > 4) throw core::InputError(where + ": at most four end faces");
  return out;
}

// True when times are t_k = kT/K for K = times.size() − 1 (to 1e-9·T), K within the limits.
bool OnEqualGrid(const std::vector<double>& times, double horizon) {
  const int segments = static_cast<int>(times.size()) - 1;
  if (segments < 1 || segments > kMaxSegments) return false;
  for (int k = 0; k <= segments; ++k) {
    if (std::abs(times[k] - horizon * k / segments) > 1e-9 * horizon) return false;
  }
  return true;
}

// A file with nodes and a top-level q0/p0 (every shoot JSON: the first node's state) that
// disagree was edited or is corrupt: which of the two is meant cannot be known, so neither is
// used (docs/guarantees.md, "Files").
void CheckStartAgreesWithNodes(const nlohmann::json& doc, const Vector10& first,
                               const std::string& where) {
  for (const auto& [key, offset] : {std::pair{"q0", 0}, std::pair{"p0", 5}}) {
    if (!doc.contains(key) || doc[key].is_null()) continue;
    const Eigen::VectorXd given = Numbers(doc[key], 5, where + ": " + key);
    const Eigen::VectorXd node = first.segment(offset, 5);
    const double scale = std::max(1.0, node.cwiseAbs().maxCoeff());
    if (!((given - node).cwiseAbs().maxCoeff() <= 1e-12 * scale)) {
      throw core::InputError(fmt::format(
          "{}: '{}' disagrees with the first node (by {:.3g}); the file was edited or is corrupt",
          where, key, (given - node).cwiseAbs().maxCoeff()));
    }
  }
}

Guess FromJson(const std::string& text, const std::string& where, const ShootingProblem& problem,
               GuessGrid grid) {
  const nlohmann::json doc = ParseJsonInput(text, where);
  if (!doc.is_object()) throw core::InputError(where + " must hold a JSON object");
  Guess guess;
  guess.structure = ArcStructure::SingleInterior(problem.segments);
  try {
    const bool has_arcs = doc.contains("arcs") && doc["arcs"].is_array() && doc["arcs"].size() > 1;
    if (doc.contains("nodes") && doc["nodes"].is_array() && !doc["nodes"].empty()) {
      std::vector<double> times;
      std::vector<Vector10> states;
      for (const auto& node : doc["nodes"]) {
        const Eigen::VectorXd v = Numbers(node, 11, where + ": each node [t, z1..z10]");
        times.push_back(v[0]);
        states.push_back(v.tail(10));
      }
      CheckStartAgreesWithNodes(doc, states.front(), where);
      const bool keep =
          has_arcs || (grid == GuessGrid::kSavedWhenEqual && OnEqualGrid(times, problem.horizon));
      if (keep) {
        // A multi-arc solution, or nodes kept as saved: its own nodes, exactly.
        guess.structure = has_arcs ? ArcsFromJson(doc["arcs"], problem.horizon, where)
                                   : ArcStructure::SingleInterior(int(states.size()) - 1);
        if (has_arcs && doc.contains("end_faces"))
          guess.structure.end_faces = EndFacesFromJson(doc["end_faces"], where);
        if (static_cast<int>(states.size()) != guess.structure.total_segments() + 1) {
          throw core::InputError(where + ": the node count does not match the arcs");
        }
        guess.nodes.resize(10, Eigen::Index(states.size()));
        for (std::size_t k = 0; k < states.size(); ++k)
          guess.nodes.col(Eigen::Index(k)) = states[k];
      } else {
        guess.nodes = NodesFromTrajectory(problem, times, states, true);
      }
      guess.kind = "json nodes";
      return guess;
    }
    if (!doc.contains("q0") || !doc.contains("p0")) {
      throw core::InputError(where + ": needs 'q0' and 'p0' (or 'nodes')");
    }
    Vector10 z0;
    // Both read before the comma initializer: a throw inside it would unwind through its
    // destructor, which asserts that every coefficient was given (found by the fuzzer).
    const Eigen::VectorXd q0 = Numbers(doc["q0"], 5, where + ": q0");
    const Eigen::VectorXd p0 = Numbers(doc["p0"], 5, where + ": p0");
    z0 << q0, p0;
    guess.nodes = NodesFromInitialState(problem, z0);
    guess.kind = "json q0/p0";
    return guess;
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(where + " is malformed: " + e.what());
  }
}

// A path without costates on its own grid, resampled to an equal grid and given costates by
// the fit of the direct stage (direct_transcription.h).
Nodes FromPathWithoutCostates(const ShootingProblem& problem, const CsvTable& table,
                              const std::string& where) {
  const auto rows = Columns(table, kStateColumns);
  if (rows.size() < 3) throw core::InputError(where + ": a path needs at least 3 rows");
  if (std::abs(rows.front()[0]) > 1e-9 ||
      std::abs(rows.back()[0] - problem.horizon) > 1e-6 * problem.horizon) {
    throw core::InputError(
        fmt::format("{}: the path must run from t = 0 to T = {:g}", where, problem.horizon));
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!(rows[i][0] > rows[i - 1][0])) {
      throw core::InputError(fmt::format("{}: times must increase (row {})", where, i + 1));
    }
  }
  const int n = static_cast<int>(std::clamp<std::size_t>(rows.size() - 1, 40, 400));
  DirectSolution path;
  path.times = Eigen::VectorXd::LinSpaced(n + 1, 0.0, problem.horizon);
  path.q.resize(5, n + 1);
  std::size_t i = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = path.times[k];
    while (i + 2 < rows.size() && rows[i + 1][0] <= t) ++i;
    const double w = std::clamp((t - rows[i][0]) / (rows[i + 1][0] - rows[i][0]), 0.0, 1.0);
    for (int c = 0; c < 5; ++c) path.q(c, k) = (1 - w) * rows[i][1 + c] + w * rows[i + 1][1 + c];
  }
  const double h = problem.horizon / n;
  path.u = (path.q.bottomRows(2).rightCols(n) - path.q.bottomRows(2).leftCols(n)) / h;
  path.energy = path.u.squaredNorm() * h;
  return EstimateShootingNodes(problem, path);
}

Guess FromCsv(const std::string& text, const std::string& where, const ShootingProblem& problem) {
  const CsvTable table = ParseCsv(text, where);
  RequireColumns(table, kStateColumns, where);
  if (table.rows.empty()) throw core::InputError(where + " has no rows");
  Guess guess;
  guess.structure = ArcStructure::SingleInterior(problem.segments);
  if (!table.has(kCostateColumns)) {
    guess.nodes = FromPathWithoutCostates(problem, table, where);
    guess.kind = "csv without costates";
    return guess;
  }
  std::vector<std::string> columns = kStateColumns;
  columns.insert(columns.end(), kCostateColumns.begin(), kCostateColumns.end());
  std::vector<double> times;
  std::vector<Vector10> states;
  for (const auto& row : Columns(table, columns)) {
    times.push_back(row[0]);
    states.push_back(Eigen::Map<const Vector10>(row.data() + 1));
  }
  guess.nodes = NodesFromTrajectory(problem, times, states, true);
  guess.kind = table.rows.size() == 1 ? "csv initial point" : "csv trajectory";
  return guess;
}

// JSON when it starts like a JSON document (an object, an array, a number or a string: a CSV
// starts with its header's letters), so that "[…]" or "42" is refused as JSON, not read as CSV.
bool LooksLikeJson(std::string_view text) {
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first == text.size()) return false;
  const char c = text[first];
  return c == '{' || c == '[' || c == '"' || c == '-' ||
         std::isdigit(static_cast<unsigned char>(c));
}

// Lone carriage returns (old Mac line endings) as newlines, so the CSV reader sees its rows.
std::string WithNewlines(std::string_view text) {
  std::string out(text);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i] == '\r' && (i + 1 == out.size() || out[i + 1] != '\n')) out[i] = '\n';
  }
  return out;
}

}  // namespace

Guess ParseGuess(const std::string& raw, const std::string& where, const ShootingProblem& problem,
                 GuessGrid grid) {
  const std::string_view text = WithoutByteOrderMark(raw);
  if (text.find_first_not_of(" \t\r\n\f\v") == std::string_view::npos) {
    throw core::InputError(where + " is empty");
  }
  try {
    return LooksLikeJson(text) ? FromJson(std::string(text), where, problem, grid)
                               : FromCsv(WithNewlines(text), where, problem);
  } catch (const core::InputError& e) {
    const std::string message = e.what();
    throw core::InputError(message.rfind(where, 0) == 0 ? message : where + ": " + message);
  }
}

Guess ReadGuess(const std::string& path, const ShootingProblem& problem, GuessGrid grid) {
  return ParseGuess(ReadInputFile(path, "guess file"), "guess file '" + path + "'", problem, grid);
}

ArcStructure StructureFromJson(const nlohmann::json& arcs, const nlohmann::json& end_faces,
                               double horizon, const std::string& where) {
  try {
    ArcStructure s = ArcsFromJson(arcs, horizon, where);
    if (end_faces.is_array()) s.end_faces = EndFacesFromJson(end_faces, where);
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(where + " is malformed: " + e.what());
  }
}

}  // namespace nauplius::shooting
