#include "nauplius/shooting/io/simulate_run.h"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::shooting {

namespace {

std::string ThetaName(int leg) { return "theta" + std::to_string(leg + 1); }

int LegColumnCount(const CsvTable& table, const std::string& where) {
  int legs = 0;
  while (legs < core::kMaxLegs + 1 && table.column(ThetaName(legs)) >= 0) ++legs;
  if (legs == 0) {
    throw core::InputError(where + ": header must have the columns t,theta1,...,thetaN (N = 1 to " +
                           std::to_string(core::kMaxLegs) + " legs)");
  }
  if (legs > core::kMaxLegs) {
    throw core::InputError(fmt::format("{}: at most {} legs (theta1..theta{})", where,
                                       core::kMaxLegs, core::kMaxLegs));
  }
  // A leg column after a gap (theta1, theta3) is a mistake, not a leg to leave out.
  for (const std::string& name : table.header) {
    const bool numbered = name.size() > 5 && name.compare(0, 5, "theta") == 0 &&
                          name.find_first_not_of("0123456789", 5) == std::string::npos;
    // More than three digits is beyond any leg (and beyond what std::stoi may hold).
    if (numbered && (name.size() > 8 || std::stoi(name.substr(5)) > legs)) {
      throw core::InputError(fmt::format("{}: column {} without {}", where, name, ThetaName(legs)));
    }
  }
  return legs;
}

std::vector<double> Row(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

hamiltonian::LegPath LegPathFromCsv(const std::string& file) {
  const std::string where = "leg file '" + file + "'";
  const CsvTable table = ReadCsv(file, "leg file");
  const int legs = LegColumnCount(table, where);
  std::vector<std::string> names = {"t"};
  for (int leg = 0; leg < legs; ++leg) names.push_back(ThetaName(leg));
  RequireColumns(table, names, where);
  const auto rows = Columns(table, names);
  hamiltonian::LegPath path;
  path.times.resize(static_cast<Eigen::Index>(rows.size()));
  path.angles.resize(static_cast<Eigen::Index>(rows.size()), legs);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    path.times[Eigen::Index(k)] = rows[k][0];
    for (int leg = 0; leg < legs; ++leg) path.angles(Eigen::Index(k), leg) = rows[k][leg + 1];
  }
  try {
    hamiltonian::ValidateLegPath(path);
  } catch (const core::InputError& e) {
    throw core::InputError(where + ": " + e.what());
  }
  return path;
}

double RotationalResistanceNamed(const std::string& choice, int legs) {
  if (choice == "default") return core::DefaultModel(legs).rotational_resistance;
  if (choice == "paper") return core::kRotationalResistance;
  if (choice == "derived") return core::DerivedRotationalResistance(legs);
  const std::string why =
      "--rotational-resistance must be default, paper, derived or a number > 0, got '" + choice +
      "'";
  double value = 0.0;
  try {
    value = EvaluateExpression(choice);
  } catch (const std::invalid_argument&) {
    throw core::InputError(why);
  }
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw core::InputError(why);
  }
  return value;
}

core::SwimmerModel StrokeModel(const hamiltonian::LegPath& path, const std::string& choice) {
  core::SwimmerModel model;
  model.legs = static_cast<int>(path.angles.cols());
  model.rotational_resistance = RotationalResistanceNamed(choice, model.legs);
  core::ValidateModel(model);
  return model;
}

StrokeRun SimulateRun(const core::SwimmerModel& model, const hamiltonian::LegPath& path,
                      const Eigen::Vector3d& pose0,
                      const hamiltonian::IntegratorOptions& integrator, int samples_per_piece) {
  StrokeRun run;
  std::vector<std::vector<double>>& rows = run.rows;
  const int n = model.legs;
  const hamiltonian::StrokeResult result =
      hamiltonian::SimulateStroke(model, path, pose0, integrator, samples_per_piece,
                                  [&](double t, const double* q, const double* u) {
                                    std::vector<double> row = {t};
                                    row.insert(row.end(), q, q + 3 + n);
                                    row.insert(row.end(), u, u + n);
                                    rows.push_back(std::move(row));
                                  });
  nlohmann::json& doc = run.summary;
  doc["legs"] = n;
  doc["rotational_resistance"] = model.rotational_resistance;
  if (!result.status.ok()) {
    doc["status"] = "integration_failed";
    doc["reason"] = fmt::format("integration failed at t = {:.6g}: {}", result.status.t_reached,
                                result.status.message);
    return run;
  }
  doc["status"] = "ok";
  doc["qT"] = Row(result.q_final);
  doc["energy"] = result.energy;
  doc["net_rotation"] = result.net_rotation;
  doc["net_displacement"] = {result.net_displacement[0], result.net_displacement[1]};
  doc["T"] = path.times[path.times.size() - 1] - path.times[0];
  doc["steps"] = result.status.steps;
  doc["rtol"] = integrator.rtol;
  run.columns = {"t", "x", "y", "phi"};
  for (int leg = 0; leg < n; ++leg) run.columns.push_back(ThetaName(leg));
  for (int leg = 0; leg < n; ++leg) run.columns.push_back("u" + std::to_string(leg + 1));
  return run;
}

}  // namespace nauplius::shooting
