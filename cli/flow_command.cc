// `nauplius flow`: the normal extremal flow (exponential map) of docs/model.md §3 from (q0, p0)
// over [0, T], with the state-transition matrix on request (docs/cli.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/flow_run.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

struct FlowCommandOptions {
  OutputOptions output;
  IntegrationOptions integration;
  std::string q0, p0, horizon = "2*pi", sensitivity_method = "augmented";
  std::optional<std::string> csv;
  bool sensitivities = false;
  int samples = 200;
};

// Samples in one CSV: enough for any plot, bounded so a typo cannot fill the disk.
constexpr int kMaxSamples = 10000000;

// An integration that failed: one line on stderr, and the JSON (when asked for) says why.
int ReportFailure(const FlowCommandOptions& options, const std::string& what,
                  const hamiltonian::IntegrationStatus& status) {
  const std::string reason =
      fmt::format("{} at t = {:.6g}: {}", what, status.t_reached, status.message);
  if (Interrupted()) return kExitInterrupted;
  if (!options.output.text()) {
    EmitJson(options.output, {{"status", "integration_failed"},
                              {"reason", reason},
                              {"code", hamiltonian::IntegrationCodeName(status.code)},
                              {"t_reached", status.t_reached}});
  }
  std::cerr << "nauplius: " << reason << '\n';
  return kExitNotConverged;
}

int RunFlow(const FlowCommandOptions& options) {
  const std::vector<double> q0 =
      shooting::ParseNumberList(options.q0, "--q0", 5, "x,y,phi,theta1,theta2");
  const std::vector<double> p0 = shooting::ParseNumberList(options.p0, "--p0", 5, "p1,...,p5");
  options.output.Validate();
  if (options.csv) shooting::ValidateOutputPath(*options.csv, "--csv");
  const double horizon = ParseValue(options.horizon, "--T");
  if (options.samples < 1 || options.samples > kMaxSamples) {
    throw core::InputError(fmt::format("--samples must be between 1 and {}", kMaxSamples));
  }
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator = options.integration.ToIntegrator();
  if (options.sensitivity_method == "augmented") {
    flow_options.sensitivity_method = hamiltonian::SensitivityMethod::kAugmented;
  } else if (options.sensitivity_method == "staggered") {
    flow_options.sensitivity_method = hamiltonian::SensitivityMethod::kStaggered;
  } else {
    throw core::InputError("--sensitivity-method must be 'augmented' or 'staggered'");
  }
  Eigen::VectorXd z0(10);
  for (int i = 0; i < 5; ++i) z0[i] = q0[i], z0[5 + i] = p0[i];
  // The samples go to the CSV as they are computed (10⁷ rows are 2.3 GB); the file appears
  // only when the whole run succeeded.
  std::optional<shooting::CsvWriter> csv;
  if (options.csv) {
    csv.emplace(*options.csv,
                std::vector<std::string>{"t", "x", "y", "phi", "theta1", "theta2", "px", "py",
                                         "pphi", "ptheta1", "ptheta2", "u1", "u2", "H"});
  }
  const hamiltonian::FlowRun run = hamiltonian::RunNormalFlow(
      flow_options, z0, horizon, csv ? options.samples : 0, options.sensitivities,
      [&](const double* row) { csv->Row(row, hamiltonian::kFlowSampleColumns); });
  if (!run.status.ok()) return ReportFailure(options, "integration failed", run.status);
  if (!run.stm_status.ok()) {
    return ReportFailure(options, "sensitivity integration failed", run.stm_status);
  }
  if (csv) csv->Commit();
  const Eigen::VectorXd& z = run.z_end;
  const double h0 = run.h0, drift = run.h_drift, quadrature = run.energy_quadrature;
  const hamiltonian::IntegrationStatus& status = run.status;
  const Eigen::MatrixXd& stm = run.stm;
  const double energy = 2.0 * h0 * horizon;
  if (!options.output.text()) {
    nlohmann::json doc;
    doc["status"] = "ok";
    doc["qT"] = JsonArray(z.head(5));
    doc["pT"] = JsonArray(z.tail(5));
    doc["H0"] = h0;
    doc["H_drift"] = drift;
    doc["H_drift_relative"] = h0 > 0.0 ? drift / h0 : 0.0;
    doc["energy"] = energy;
    doc["energy_quadrature"] = quadrature;
    doc["T"] = horizon;
    doc["rtol"] = options.integration.rtol;
    doc["atol"] = options.integration.atol;
    doc["steps"] = status.steps;
    doc["rhs_evaluations"] = status.rhs_evaluations;
    if (options.sensitivities) doc["stm"] = JsonRows(stm);
    EmitJson(options.output, doc);
    return kExitSuccess;
  }
  std::cout << fmt::format("q(T) = ({:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g})\n", z[0], z[1],
                           z[2], z[3], z[4]);
  std::cout << fmt::format("p(T) = ({:.12g}, {:.12g}, {:.12g}, {:.12g}, {:.12g})\n", z[5], z[6],
                           z[7], z[8], z[9]);
  std::cout << fmt::format("H0 = {:.15g}   max |H(t) - H0| = {:.3e}\n", h0, drift);
  std::cout << fmt::format("energy 2*H*T = {:.15g}   quadrature of |u|^2 = {:.15g}\n", energy,
                           quadrature);
  std::cout << fmt::format("{} steps, {} right-hand-side evaluations (rtol {:g}, atol {:g})\n",
                           status.steps, status.rhs_evaluations, options.integration.rtol,
                           options.integration.atol);
  if (options.sensitivities) {
    std::cout << "state-transition matrix dz(T)/dz(0) (row i = dz_i(T)/dz_j(0)):\n";
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j) std::cout << fmt::format(" {:12.5e}", stm(i, j));
      std::cout << '\n';
    }
  }
  return kExitSuccess;
}

}  // namespace

void RegisterFlowCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<FlowCommandOptions>();
  CLI::App* command =
      app.add_subcommand("flow", "Normal extremal flow (exponential map) from (q0, p0)");
  command->add_option("--q0", options->q0, "Initial state x,y,phi,theta1,theta2")
      ->required()
      ->type_name("X,Y,PHI,T1,T2");
  command->add_option("--p0", options->p0, "Initial costate (5 numbers)")
      ->required()
      ->type_name("P1,...,P5");
  command->add_option("--T", options->horizon, "Time horizon (expression)")->default_val("2*pi");
  command->add_flag("--sensitivities", options->sensitivities,
                    "Also compute the state-transition matrix dz(T)/dz(0)");
  command
      ->add_option("--sensitivity-method", options->sensitivity_method,
                   "augmented (one plain ODE for (z, STM), default) or staggered (CVODES)")
      ->default_val("augmented");
  command->add_option("--csv", options->csv, "Write the trajectory t,q,p,u,H to FILE")
      ->type_name("FILE");
  command->add_option("--samples", options->samples, "Number of CSV intervals")->default_val(200);
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunFlow(*options); });
}

}  // namespace nauplius::cli
