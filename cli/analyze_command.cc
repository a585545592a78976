// `nauplius analyze FILE.json`: the second-order verdict (docs/methods.md §M8) and the Euler
// elastica fit of an extremal written by `shoot --json`, after re-verifying it at the
// verification tolerance on the problem the file names (shooting/io/analyze_run.h).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "nauplius/cli/command_support.h"
#include "nauplius/shooting/io/analyze_run.h"
#include "nauplius/shooting/io/files.h"

namespace nauplius::cli {

namespace {

struct AnalyzeOptions {
  OutputOptions output;
  std::string file;
  double scan_horizon = 0.0;
};

void PrintText(const nlohmann::json& doc) {
  const nlohmann::json& so = doc["second_order"];
  std::cout << fmt::format("energy {:.12g}  {}\n", doc["energy"].get<double>(),
                           doc["converged"].get<bool>() ? "verified" : "NOT verified");
  std::cout << fmt::format("second order ({} test): {} — {}\n", so["test"].get<std::string>(),
                           so["verdict"].get<std::string>(), so["reason"].get<std::string>());
  if (!so["first_conjugate_time"].is_null()) {
    std::cout << fmt::format("first conjugate time {:.10g}\n",
                             so["first_conjugate_time"].get<double>());
  }
  const nlohmann::json& fit = doc["elastica_fit"];
  if (fit["fitted"].get<bool>()) {
    std::cout << fmt::format(
        "Euler elastica: {} (curvature = {:.6g} x + {:.6g} y + {:.6g}, relative residual {:.3e})\n",
        fit["is_elastica"].get<bool>() ? "yes" : "no", fit["curvature"]["x"].get<double>(),
        fit["curvature"]["y"].get<double>(), fit["curvature"]["constant"].get<double>(),
        fit["relative_residual"].get<double>());
  } else {
    std::cout << "Euler elastica: not fitted (" << fit["message"].get<std::string>() << ")\n";
  }
}

int RunAnalyze(const AnalyzeOptions& options) {
  options.output.Validate();
  const std::string where = "'" + options.file + "'";
  const std::string text = shooting::ReadInputFile(options.file, "shoot JSON");
  shooting::AnalyzeSettings settings;
  settings.scan_horizon = options.scan_horizon;
  settings.stop = RunStopToken();
  shooting::AnalyzeOutcome outcome = shooting::AnalyzeShootJson(text, where, settings);
  outcome.document["file"] = options.file;
  if (options.output.text()) {
    PrintText(outcome.document);
  } else {
    EmitJson(options.output, outcome.document);
  }
  if (Interrupted()) return kExitInterrupted;
  if (!outcome.converged) {
    const auto& unmet = outcome.document["unmet"];
    std::cerr << "nauplius: the extremal in " << where << " does not verify"
              << (unmet.empty() ? std::string() : ": " + unmet[0].get<std::string>()) << '\n';
    return kExitNotConverged;
  }
  return kExitSuccess;
}

}  // namespace

void RegisterAnalyzeCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* command = app.add_subcommand(
      "analyze", "Second-order verdict (local minimum?) and Euler-elastica fit of a shoot JSON");
  command->add_option("file", options->file, "A JSON written by shoot --json")
      ->required()
      ->type_name("FILE.json");
  command
      ->add_option("--conjugate-horizon", options->scan_horizon,
                   "List conjugate times up to this time (default: T); the verdict uses (0, T]")
      ->default_val(0.0);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunAnalyze(*options); });
}

}  // namespace nauplius::cli
