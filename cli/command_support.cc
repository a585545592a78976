#include "nauplius/cli/command_support.h"

#include <fstream>
#include <iostream>
#include <stdexcept>

#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

void AddOutputOptions(CLI::App& command, OutputOptions& options) {
  command
      .add_option("--json", options.json_path,
                  "Write the result as JSON to FILE ('-' = standard output)")
      ->type_name("FILE");
}

void EmitJson(const OutputOptions& options, const nlohmann::json& document) {
  if (options.json_path == "-") {
    std::cout << document.dump(2) << '\n';
    return;
  }
  std::ofstream out(options.json_path);
  if (!out) throw std::invalid_argument("cannot write JSON file '" + options.json_path + "'");
  out << document.dump(2) << '\n';
  if (!out) throw std::invalid_argument("cannot write JSON file '" + options.json_path + "'");
}

hamiltonian::IntegratorOptions IntegrationOptions::ToIntegrator() const {
  hamiltonian::IntegratorOptions options;
  options.rtol = rtol;
  options.atol = atol;
  options.max_steps = max_steps;
  if (method == "adams") {
    options.method = hamiltonian::IntegrationMethod::kAdams;
  } else if (method == "bdf") {
    options.method = hamiltonian::IntegrationMethod::kBdf;
  } else {
    throw std::invalid_argument("--method must be 'adams' or 'bdf', got '" + method + "'");
  }
  hamiltonian::ValidateOptions(options);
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
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + ": " + e.what());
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

}  // namespace nauplius::cli
