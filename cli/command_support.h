// Shared plumbing of the `nauplius` subcommands (docs/cli.md): the --json destination, the
// integration options, strict parsing of number options, exit statuses, the run's stop token
// (Ctrl-C, --max-seconds) and the registration signature every subcommand file implements.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "nauplius/core/stop_token.h"
#include "nauplius/hamiltonian/ode_solver.h"

namespace nauplius::cli {

// Exit statuses (docs/guarantees.md).
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitNotConverged = 1;  // ran, but did not meet its tolerances; I/O failed
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 130;  // Ctrl-C

// Default time budgets (docs/cli.md): every run ends by itself; --max-seconds 0 lifts them.
inline constexpr double kDefaultShootSeconds = 600.0;
inline constexpr double kDefaultSweepSeconds = 3600.0;

// Options every subcommand accepts.
struct OutputOptions {
  std::string json_path;  // empty: human-readable text on stdout; "-": JSON on stdout
  bool json_given = false;
  bool text() const { return !json_given; }
  // Throws core::InputError for an empty or unwritable --json path (checked before computing).
  void Validate() const;
};

// Adds --json FILE to `command`.
void AddOutputOptions(CLI::App& command, OutputOptions& options);

// Writes `document` (pretty-printed) to options.json_path, atomically. Throws core::IoError.
void EmitJson(const OutputOptions& options, const nlohmann::json& document);

// --rtol, --atol, --method, --max-steps for subcommands that integrate (defaults:
// hamiltonian/ode_solver.h).
struct IntegrationOptions {
  double rtol = hamiltonian::kDefaultRtol;
  double atol = hamiltonian::kDefaultAtol;
  std::string method = "adams";
  long max_steps = hamiltonian::kDefaultMaxSteps;
  // Throws core::InputError for bad tolerances or an unknown method.
  hamiltonian::IntegratorOptions ToIntegrator() const;
};
// The current values of `options` are the documented defaults.
void AddIntegrationOptions(CLI::App& command, IntegrationOptions& options);

// A number option given as an expression ("2*pi"); throws core::InputError naming it (also
// for an empty value).
double ParseValue(const std::string& text, const std::string& option);

// The JSON array of an Eigen vector or of a matrix's rows.
nlohmann::json JsonArray(const Eigen::VectorXd& v);
nlohmann::json JsonRows(const Eigen::MatrixXd& m);

// The process's stop token: cancelled by SIGINT/SIGTERM (installed by main).
const core::StopToken& RunStopToken();
void InstallInterruptHandler();
bool Interrupted();

// Each subcommand file registers itself; `exit_status` receives the command's status.
void RegisterBracketsCommand(CLI::App& app, int& exit_status);
void RegisterFlowCommand(CLI::App& app, int& exit_status);
void RegisterSimulateCommand(CLI::App& app, int& exit_status);
void RegisterShootCommand(CLI::App& app, int& exit_status);
void RegisterAbnormalCommand(CLI::App& app, int& exit_status);
void RegisterPaperCommand(CLI::App& app, int& exit_status);
void RegisterSweepCommand(CLI::App& app, int& exit_status);
void RegisterAnalyzeCommand(CLI::App& app, int& exit_status);
void RegisterAtlasCommand(CLI::App& app, int& exit_status);

}  // namespace nauplius::cli
