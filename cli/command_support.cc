#include "nauplius/cli/command_support.h"

#include <atomic>
#include <csignal>
#include <iostream>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

std::atomic<bool> interrupted{false};

// The first SIGINT/SIGTERM asks the run to stop and write what it has (docs/cli.md); a second
// one ends the process at once (the default action, restored by SA_RESETHAND).
extern "C" void OnInterrupt(int) { interrupted.store(true); }

}  // namespace

void OutputOptions::Validate() const {
  if (!json_given || json_path == "-") return;
  shooting::ValidateOutputPath(json_path, "--json");
}

void AddOutputOptions(CLI::App& command, OutputOptions& options) {
  command
      .add_option_function<std::string>(
          "--json",
          [&options](const std::string& path) {
            options.json_path = path;
            options.json_given = true;
          },
          "Write the result as JSON to FILE ('-' = standard output)")
      ->type_name("FILE");
}

void EmitJson(const OutputOptions& options, const nlohmann::json& document) {
  // Non-finite numbers (an unconverged residual) become null, as JSON has no infinity.
  const std::string text =
      document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + '\n';
  if (options.json_path == "-") {
    std::cout << text << std::flush;
    if (!std::cout) throw core::IoError("cannot write JSON to standard output");
    return;
  }
  shooting::WriteFileAtomically(options.json_path, text);
}

hamiltonian::IntegratorOptions IntegrationOptions::ToIntegrator() const {
  hamiltonian::IntegratorOptions options;
  options.rtol = rtol;
  options.atol = atol;
  options.max_steps = max_steps;
  options.method = hamiltonian::ParseIntegrationMethod(method);
  hamiltonian::ValidateOptions(options);
  options.stop = RunStopToken();
  return options;
}

void AddIntegrationOptions(CLI::App& command, IntegrationOptions& options) {
  command.add_option("--rtol", options.rtol, "Relative tolerance of the integrator")
      ->default_val(options.rtol);
  command.add_option("--atol", options.atol, "Absolute tolerance of the integrator")
      ->default_val(options.atol);
  command.add_option("--method", options.method, "Integrator: adams (non-stiff) or bdf")
      ->default_val("adams");
  command
      .add_option("--max-steps", options.max_steps,
                  "Most internal integrator steps per integration call")
      ->default_val(hamiltonian::kDefaultMaxSteps);
}

double ParseValue(const std::string& text, const std::string& option) {
  try {
    return shooting::EvaluateExpression(text);
  } catch (const core::InputError& e) {
    throw core::InputError(option + ": " + e.what());
  }
}

nlohmann::json JsonArray(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(x);
  return a;
}

nlohmann::json JsonRows(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(JsonArray(m.row(i).transpose()));
  return rows;
}

const core::StopToken& RunStopToken() {
  static const core::StopToken token = core::StopToken::After(0.0, &interrupted);
  return token;
}

void InstallInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool Interrupted() { return interrupted.load(); }

}  // namespace nauplius::cli
