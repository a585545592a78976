// `nauplius simulate`: swim with prescribed, piecewise-linear leg angles (docs/model.md §2, §7).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

struct SimulateOptions {
  OutputOptions output;
  IntegrationOptions integration;
  std::string legs, example, q0 = "0,0,0";
  std::optional<std::string> csv;
  int samples = 50;
};

constexpr int kMaxSamplesPerPiece = 100000;

hamiltonian::LegPath LoadLegPath(const SimulateOptions& options) {
  if (!options.example.empty()) {
    if (options.example != "triangle") {
      throw core::InputError("unknown example '" + options.example + "' (known: triangle)");
    }
    return hamiltonian::TriangleStroke();
  }
  const shooting::CsvTable table = shooting::ReadCsv(options.legs, "leg file");
  shooting::RequireColumns(table, {"t", "theta1", "theta2"}, "leg file '" + options.legs + "'");
  const auto rows = shooting::Columns(table, {"t", "theta1", "theta2"});
  hamiltonian::LegPath path;
  path.times.resize(static_cast<Eigen::Index>(rows.size()));
  path.angles.resize(static_cast<Eigen::Index>(rows.size()), 2);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    path.times[Eigen::Index(k)] = rows[k][0];
    path.angles(Eigen::Index(k), 0) = rows[k][1];
    path.angles(Eigen::Index(k), 1) = rows[k][2];
  }
  try {
    hamiltonian::ValidateLegPath(path);
  } catch (const core::InputError& e) {
    throw core::InputError("leg file '" + options.legs + "': " + e.what());
  }
  return path;
}

int RunSimulate(const SimulateOptions& options) {
  options.output.Validate();
  if (options.csv) shooting::ValidateOutputPath(*options.csv, "--csv");
  if (options.legs.empty() == options.example.empty()) {
    throw core::InputError("give exactly one of --legs FILE.csv and --example NAME");
  }
  const std::vector<double> pose = shooting::ParseNumberList(options.q0, "--q0", 3, "x,y,phi");
  if (options.samples < 1 || options.samples > kMaxSamplesPerPiece) {
    throw core::InputError(fmt::format("--samples must be between 1 and {}", kMaxSamplesPerPiece));
  }
  const hamiltonian::LegPath path = LoadLegPath(options);
  std::vector<std::vector<double>> rows;
  const hamiltonian::StrokeResult result = hamiltonian::SimulateStroke(
      core::SwimmerModel{2}, path, Eigen::Vector3d(pose[0], pose[1], pose[2]),
      options.integration.ToIntegrator(), options.csv ? options.samples : 0,
      [&](double t, const double* q, const double* u) {
        rows.push_back({t, q[0], q[1], q[2], q[3], q[4], u[0], u[1]});
      });
  if (!result.status.ok()) {
    if (Interrupted()) return kExitInterrupted;
    const std::string reason = fmt::format("integration failed at t = {:.6g}: {}",
                                           result.status.t_reached, result.status.message);
    if (!options.output.text()) {
      EmitJson(options.output, {{"status", "integration_failed"}, {"reason", reason}});
    }
    std::cerr << "nauplius: " << reason << '\n';
    return kExitNotConverged;
  }
  if (options.csv) {
    shooting::WriteCsv(*options.csv, {"t", "x", "y", "phi", "theta1", "theta2", "u1", "u2"}, rows);
  }
  if (!options.output.text()) {
    nlohmann::json doc;
    doc["status"] = "ok";
    doc["qT"] = JsonArray(result.q_final);
    doc["energy"] = result.energy;
    doc["net_rotation"] = result.net_rotation;
    doc["net_displacement"] = JsonArray(result.net_displacement);
    doc["T"] = path.times[path.times.size() - 1] - path.times[0];
    doc["steps"] = result.status.steps;
    doc["rtol"] = options.integration.rtol;
    EmitJson(options.output, doc);
    return kExitSuccess;
  }
  const auto& q = result.q_final;
  std::cout << fmt::format("q(T) = ({:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g})\n", q[0], q[1],
                           q[2], q[3], q[4]);
  std::cout << fmt::format("energy = {:.15g}\n", result.energy);
  std::cout << fmt::format("net rotation = {:.15g}\n", result.net_rotation);
  std::cout << fmt::format("net displacement = ({:.12g}, {:.12g})\n", result.net_displacement[0],
                           result.net_displacement[1]);
  if (options.example == "triangle") {
    std::cout << fmt::format(
        "paper (docs/model.md 7): net rotation -pi/6 = {:.15g}, energy 6*pi = {:.15g}, "
        "final position printed as (0.0071, 0.0019)\n",
        -std::numbers::pi / 6, 6 * std::numbers::pi);
  }
  return kExitSuccess;
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* command =
      app.add_subcommand("simulate", "Swim with prescribed piecewise-linear leg angles");
  command->add_option("--legs", options->legs, "Leg path CSV with header t,theta1,theta2")
      ->type_name("FILE.csv");
  command->add_option("--example", options->example, "Built-in leg path: triangle")
      ->type_name("NAME");
  command->add_option("--q0", options->q0, "Initial body pose x,y,phi")->default_val("0,0,0");
  command->add_option("--csv", options->csv, "Write the trajectory t,q,u to FILE")
      ->type_name("FILE");
  command->add_option("--samples", options->samples, "CSV samples per linear piece")
      ->default_val(50);
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunSimulate(*options); });
}

}  // namespace nauplius::cli
