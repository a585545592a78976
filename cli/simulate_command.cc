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
#include "nauplius/shooting/io/simulate_run.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

struct SimulateOptions {
  OutputOptions output;
  IntegrationOptions integration;
  std::string legs, example, q0 = "0,0,0", rotational_resistance = "default";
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
  return shooting::LegPathFromCsv(options.legs);
}

void PrintStroke(const SimulateOptions& options, const nlohmann::json& doc) {
  const std::vector<double> q = doc["qT"].get<std::vector<double>>();
  std::string state;
  for (std::size_t i = 0; i < q.size(); ++i) state += fmt::format("{}{:.12g}", i ? ", " : "", q[i]);
  std::cout << fmt::format("q(T) = ({})\n", state);
  std::cout << fmt::format("energy = {:.15g}\n", doc["energy"].get<double>());
  std::cout << fmt::format("net rotation = {:.15g}\n", doc["net_rotation"].get<double>());
  std::cout << fmt::format("net displacement = ({:.12g}, {:.12g})\n",
                           doc["net_displacement"][0].get<double>(),
                           doc["net_displacement"][1].get<double>());
  if (doc["legs"].get<int>() != 2 || doc["rotational_resistance"].get<double>() != 2.0) {
    const int legs = doc["legs"].get<int>();
    std::cout << fmt::format("model: {} leg{}, rotational resistance M33 = {:.15g}\n", legs,
                             legs == 1 ? "" : "s", doc["rotational_resistance"].get<double>());
  }
  if (options.example == "triangle") {
    std::cout << fmt::format(
        "paper (docs/model.md 7): net rotation -pi/6 = {:.15g}, energy 6*pi = {:.15g}, "
        "final position printed as (0.0071, 0.0019)\n",
        -std::numbers::pi / 6, 6 * std::numbers::pi);
  }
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
  const core::SwimmerModel model = shooting::StrokeModel(path, options.rotational_resistance);
  const shooting::StrokeRun run =
      shooting::SimulateRun(model, path, Eigen::Vector3d(pose[0], pose[1], pose[2]),
                            options.integration.ToIntegrator(), options.csv ? options.samples : 0);
  const nlohmann::json& doc = run.summary;
  if (doc["status"] != "ok") {
    if (Interrupted()) return kExitInterrupted;
    if (!options.output.text()) EmitJson(options.output, doc);
    std::cerr << "nauplius: " << doc["reason"].get<std::string>() << '\n';
    return kExitNotConverged;
  }
  if (options.csv) shooting::WriteCsv(*options.csv, run.columns, run.rows);
  if (!options.output.text()) {
    EmitJson(options.output, doc);
    return kExitSuccess;
  }
  PrintStroke(options, doc);
  return kExitSuccess;
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* command =
      app.add_subcommand("simulate", "Swim with prescribed piecewise-linear leg angles");
  command
      ->add_option("--legs", options->legs,
                   "Leg path CSV with header t,theta1,...,thetaN (N = 1..6 legs)")
      ->type_name("FILE.csv");
  command
      ->add_option("--rotational-resistance", options->rotational_resistance,
                   "M33 of the model: default (paper for N <= 3, derived for N >= 4), paper (2), "
                   "derived (2N/3) or a number > N/2 (docs/model.md 10)")
      ->default_val("default");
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
