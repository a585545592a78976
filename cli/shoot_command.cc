// `nauplius shoot`: normal extremals of a boundary-value problem (MODEL.md §3, §6, §8). With
// --guess, a local solve from the guess; without, the global search (CLI.md).
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli/command_support.h"
#include "cli/extremal_report.h"
#include "cli/guess_file.h"
#include "cli/problem_options.h"
#include "shooting/extremal.h"

namespace nauplius::cli {

namespace {

struct ShootOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  std::string guess, csv, plot;
  int starts = 0;
  int max_iterations = 100;
  unsigned seed = 1;
  double max_seconds = 0.0;
};

shooting::ExtremalOptions MakeExtremalOptions(const ShootOptions& options, bool box) {
  shooting::ExtremalOptions extremal;
  extremal.shooting.flow.integrator = options.integration.ToIntegrator();
  extremal.verification.require_box = box;
  if (options.max_iterations < 1) throw std::invalid_argument("--max-iterations must be at least 1");
  extremal.shooting.max_iterations = options.max_iterations;
  // Verification stays 100× tighter than the solve.
  extremal.verification.rtol = extremal.shooting.flow.integrator.rtol / 100.0;
  extremal.verification.atol = extremal.shooting.flow.integrator.atol / 100.0;
  if (isatty(STDERR_FILENO)) {
    extremal.shooting.progress = [](int iteration, double residual) {
      std::cerr << fmt::format("\r  LM iteration {:3d}  residual {:.3e}", iteration, residual)
                << std::flush;
    };
  }
  return extremal;
}

int RunShoot(const ShootOptions& options) {
  const ResolvedProblem problem = ResolveProblem(options.problem);
  const shooting::ExtremalOptions extremal_options = MakeExtremalOptions(options, problem.box);
  if (options.guess.empty()) {
    throw std::invalid_argument("the global search is not available yet: give --guess FILE");
  }
  shooting::Nodes guess = ReadGuess(options.guess, problem.problem);
  const shooting::Extremal extremal =
      shooting::SolveExtremal(problem.problem, std::move(guess), extremal_options);
  if (extremal_options.shooting.progress) std::cerr << '\n';
  if (!options.csv.empty()) WriteTrajectoryCsv(options.csv, extremal);
  if (!options.plot.empty()) PlotExtremal(options.plot, problem, extremal);
  if (!options.output.text()) {
    nlohmann::json doc = ExtremalJson(problem, extremal, true);
    nlohmann::json summary = ExtremalJson(problem, extremal, false);
    for (const char* key : {"verification", "solve", "T", "bc", "qT", "H_drift"}) summary.erase(key);
    doc["extremals"] = nlohmann::json::array({summary});
    if (!problem.name.empty()) doc["case"] = problem.name;
    if (problem.paper_energy) doc["paper_energy"] = *problem.paper_energy;
    if (problem.peer_energy) doc["peer_energy"] = *problem.peer_energy;
    doc["box"] = problem.box;
    EmitJson(options.output, doc);
  } else {
    PrintExtremal(std::cout, problem, extremal);
  }
  return extremal.converged() ? kExitSuccess : kExitNotConverged;
}

}  // namespace

void RegisterShootCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<ShootOptions>();
  options->integration.rtol = shooting::kShootingRtol;
  options->integration.atol = shooting::kShootingAtol;
  CLI::App* command = app.add_subcommand(
      "shoot", "Verified normal extremals of a boundary-value problem (multiple shooting)");
  AddProblemOptions(*command, options->problem);
  command->add_option("--guess", options->guess,
                      "Local solve from a guess: JSON of an earlier shoot, or a CSV trajectory "
                      "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2")
      ->type_name("FILE");
  command->add_option("--starts", options->starts, "Global search: number of cold starts");
  command->add_option("--seed", options->seed, "Global search: random seed")->default_val(1);
  command->add_option("--max-seconds", options->max_seconds, "Global search: time budget");
  command->add_option("--max-iterations", options->max_iterations,
                      "Levenberg-Marquardt iterations per local solve")
      ->default_val(100);
  command->add_option("--csv", options->csv, "Write the trajectory t,q,p,u to FILE")
      ->type_name("FILE");
  command->add_option("--plot", options->plot, "Plot the extremal (FILE.png or FILE.svg)")
      ->type_name("FILE");
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunShoot(*options); });
}

}  // namespace nauplius::cli
