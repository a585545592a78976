#include "nauplius/shooting/io/guess_file.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nauplius/shooting/io/csv_table.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

Eigen::VectorXd Numbers(const nlohmann::json& array, std::size_t size, const std::string& what) {
  if (!array.is_array() || array.size() != size) {
    throw std::invalid_argument(what + " must be an array of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    if (!array[i].is_number()) throw std::invalid_argument(what + " must contain numbers");
    v[Eigen::Index(i)] = array[i].get<double>();
  }
  return v;
}

shooting::Nodes FromJson(const std::string& path, const shooting::ShootingProblem& problem) {
  std::ifstream in(path);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("guess file '" + path + "' is not valid JSON: " + e.what());
  }
  const std::string where = "guess file '" + path + "': ";
  try {
    if (doc.contains("nodes") && doc["nodes"].is_array() && !doc["nodes"].empty()) {
      std::vector<double> times;
      std::vector<Vector10> states;
      for (const auto& node : doc["nodes"]) {
        const Eigen::VectorXd v = Numbers(node, 11, where + "each node [t, z1..z10]");
        times.push_back(v[0]);
        states.push_back(v.tail(10));
      }
      return shooting::NodesFromTrajectory(problem, times, states, true);
    }
    if (!doc.contains("q0") || !doc.contains("p0")) {
      throw std::invalid_argument(where + "needs 'q0' and 'p0' (or 'nodes')");
    }
    Vector10 z0;
    z0 << Numbers(doc["q0"], 5, where + "q0"), Numbers(doc["p0"], 5, where + "p0");
    return shooting::NodesFromInitialState(problem, z0);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    throw std::invalid_argument(message.rfind(where, 0) == 0 ? message : where + message);
  }
}

shooting::Nodes FromCsv(const std::string& path, const shooting::ShootingProblem& problem) {
  const CsvTable table = ReadCsv(
      path, {"t", "x", "y", "phi", "theta1", "theta2", "px", "py", "pphi", "ptheta1", "ptheta2"},
      "guess file");
  std::vector<double> times;
  std::vector<Vector10> states;
  for (const auto& row : table.rows) {
    times.push_back(row[0]);
    states.push_back(Eigen::Map<const Vector10>(row.data() + 1));
  }
  if (times.empty()) throw std::invalid_argument("guess file '" + path + "' has no rows");
  try {
    return shooting::NodesFromTrajectory(problem, times, states, false);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("guess file '" + path + "': " + e.what());
  }
}

}  // namespace

shooting::Nodes ReadGuess(const std::string& path, const shooting::ShootingProblem& problem) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read guess file '" + path + "'");
  char first = 0;
  while (in.get(first) && std::isspace(static_cast<unsigned char>(first))) {
  }
  in.close();
  return first == '{' ? FromJson(path, problem) : FromCsv(path, problem);
}

}  // namespace nauplius::shooting
