// Shared plumbing of the `nauplius` subcommands (CLI.md): the --json destination, exit
// statuses, and the registration signature every subcommand file implements.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "nauplius/hamiltonian/ode_solver.h"

namespace nauplius::cli {

// Exit statuses of CLI.md.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitNotConverged = 1;  // ran, but did not meet its tolerances
inline constexpr int kExitBadInput = 2;

// Options every subcommand accepts.
struct OutputOptions {
  std::string json_path;  // empty: human-readable text on stdout; "-": JSON on stdout
  bool text() const { return json_path.empty(); }
};

// Adds --json FILE to `command`.
void AddOutputOptions(CLI::App& command, OutputOptions& options);

// Writes `document` (pretty-printed) to options.json_path. Throws std::invalid_argument when
// the file cannot be written.
void EmitJson(const OutputOptions& options, const nlohmann::json& document);

// --rtol, --atol, --method, --max-steps for subcommands that integrate (defaults:
// hamiltonian/ode_solver.h).
struct IntegrationOptions {
  double rtol = hamiltonian::kDefaultRtol;
  double atol = hamiltonian::kDefaultAtol;
  std::string method = "adams";
  long max_steps = hamiltonian::kDefaultMaxSteps;
  // Throws std::invalid_argument for non-positive tolerances or an unknown method.
  hamiltonian::IntegratorOptions ToIntegrator() const;
};
// The current values of `options` are the documented defaults.
void AddIntegrationOptions(CLI::App& command, IntegrationOptions& options);

// A number option given as an expression ("2*pi"); throws std::invalid_argument naming it.
double ParseValue(const std::string& text, const std::string& option);

// The JSON array of an Eigen vector or of a matrix's rows.
nlohmann::json JsonArray(const Eigen::VectorXd& v);
nlohmann::json JsonRows(const Eigen::MatrixXd& m);

// Each subcommand file registers itself; `exit_status` receives the command's status.
void RegisterBracketsCommand(CLI::App& app, int& exit_status);
void RegisterFlowCommand(CLI::App& app, int& exit_status);
void RegisterSimulateCommand(CLI::App& app, int& exit_status);
void RegisterShootCommand(CLI::App& app, int& exit_status);
void RegisterAbnormalCommand(CLI::App& app, int& exit_status);
void RegisterPaperCommand(CLI::App& app, int& exit_status);
void RegisterSweepCommand(CLI::App& app, int& exit_status);

}  // namespace nauplius::cli
