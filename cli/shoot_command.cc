// `nauplius shoot`: normal extremals of a boundary-value problem (MODEL.md §3, §6, §8). With
// --guess, a local solve from the guess; without, the global search (CLI.md).
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>

#include "nauplius/cli/command_support.h"
#include "nauplius/cli/extremal_report.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/shooting/solver/extremal.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::cli {

namespace {

struct ShootOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  std::string guess, csv, plot;
  int starts = shooting::kDefaultStarts;
  int shoot_best = shooting::kDefaultShootBest;
  double energy_window = shooting::kDefaultEnergyWindow;
  int random_starts = -1;
  int max_iterations = 100;
  int threads = 2;
  unsigned seed = 1;
  double max_seconds = 0.0;
};

shooting::ExtremalOptions MakeExtremalOptions(const ShootOptions& options, bool box) {
  shooting::ExtremalOptions extremal;
  extremal.shooting.flow.integrator = options.integration.ToIntegrator();
  extremal.verification.require_box = box;
  if (options.max_iterations < 1)
    throw std::invalid_argument("--max-iterations must be at least 1");
  extremal.shooting.max_iterations = options.max_iterations;
  extremal.shooting.threads = options.threads;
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

nlohmann::json SummaryJson(const ResolvedProblem& problem, const shooting::Extremal& extremal) {
  nlohmann::json summary = ExtremalJson(problem, extremal, false);
  for (const char* key : {"verification", "solve", "T", "bc", "qT", "H_drift"}) summary.erase(key);
  return summary;
}

// Writes the requested outputs for the reported extremal and the list of distinct ones.
int Report(const ShootOptions& options, const ResolvedProblem& problem,
           const shooting::Extremal& best, const std::vector<const shooting::Extremal*>& all,
           nlohmann::json search) {
  if (!options.csv.empty()) WriteTrajectoryCsv(options.csv, best);
  if (!options.plot.empty()) PlotExtremal(options.plot, problem, best);
  if (!options.output.text()) {
    nlohmann::json doc = ExtremalJson(problem, best, true);
    doc["extremals"] = nlohmann::json::array();
    for (const shooting::Extremal* e : all) doc["extremals"].push_back(SummaryJson(problem, *e));
    if (!problem.name.empty()) doc["case"] = problem.name;
    if (problem.paper_energy) doc["paper_energy"] = *problem.paper_energy;
    if (problem.peer_energy) doc["peer_energy"] = *problem.peer_energy;
    doc["box"] = problem.box;
    if (!search.is_null()) doc["search"] = std::move(search);
    EmitJson(options.output, doc);
  } else {
    PrintExtremal(std::cout, problem, best);
    if (all.size() > 1) {
      std::cout << fmt::format("{} distinct converged extremals (energy):", all.size());
      for (const shooting::Extremal* e : all) std::cout << fmt::format(" {:.8g}", e->energy());
      std::cout << '\n';
    }
  }
  return best.converged() ? kExitSuccess : kExitNotConverged;
}

int RunShoot(const ShootOptions& options) {
  const ResolvedProblem problem = ResolveProblem(options.problem);
  const shooting::ExtremalOptions extremal_options = MakeExtremalOptions(options, problem.box);
  if (!options.guess.empty()) {
    shooting::Nodes guess = shooting::ReadGuess(options.guess, problem.problem);
    const shooting::Extremal extremal =
        shooting::SolveExtremal(problem.problem, std::move(guess), extremal_options);
    if (extremal_options.shooting.progress) std::cerr << '\n';
    return Report(options, problem, extremal, {&extremal}, nullptr);
  }
  shooting::GlobalSearchOptions search;
  search.starts = options.starts;
  search.shoot_best = options.shoot_best;
  search.energy_window = options.energy_window;
  if (!(options.energy_window >= 0.0)) throw std::invalid_argument("--energy-window must be >= 0");
  search.random_costate_starts = options.random_starts;
  search.seed = options.seed;
  if (options.threads < 1) throw std::invalid_argument("--threads must be at least 1");
  search.threads = options.threads;
  search.max_seconds = options.max_seconds;
  search.extremal = extremal_options;
  if (search.shoot_best < 1) throw std::invalid_argument("--shoot-best must be at least 1");
  const bool tty = isatty(STDERR_FILENO);
  if (tty) {
    search.progress = [](const shooting::SearchProgress& p) {
      const std::string best = p.converged > 0 ? fmt::format("{:.8g}", p.best_energy) : "-";
      std::cerr << fmt::format("\r  global search: {:<8} {}/{}   converged {}   best E {}   ",
                               p.stage, p.done, p.total, p.converged, best)
                << std::flush;
    };
  }
  const shooting::GlobalSearchResult found = shooting::FindExtremals(problem.problem, search);
  if (tty) std::cerr << '\n';
  nlohmann::json stats = {{"starts", found.candidates},
                          {"seed", options.seed},
                          {"direct_solutions", found.direct_converged},
                          {"shooting_runs", found.shooting_runs},
                          {"converged_runs", found.converged_runs},
                          {"distinct", found.extremals.size()},
                          {"seconds", found.seconds},
                          {"direct_seconds", found.direct_seconds},
                          {"time_limited", found.time_limited}};
  if (!found.outside_box.empty()) {
    stats["outside_box"] = nlohmann::json::array();
    for (const auto& e : found.outside_box) stats["outside_box"].push_back(SummaryJson(problem, e));
  }
  std::vector<const shooting::Extremal*> all;
  for (const auto& e : found.extremals) all.push_back(&e);
  if (!found.extremals.empty())
    return Report(options, problem, found.extremals.front(), all, stats);
  if (!found.outside_box.empty())
    return Report(options, problem, found.outside_box.front(), {}, stats);
  if (found.any_attempt) return Report(options, problem, found.best_failed, {}, stats);
  std::cerr << "nauplius: the global search found no usable start (" << found.candidates
            << " candidates" << (found.time_limited ? ", time limit reached" : "") << ")\n";
  return kExitNotConverged;
}

}  // namespace

void RegisterShootCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<ShootOptions>();
  options->integration.rtol = shooting::kShootingRtol;
  options->integration.atol = shooting::kShootingAtol;
  CLI::App* command = app.add_subcommand(
      "shoot", "Verified normal extremals of a boundary-value problem (multiple shooting)");
  AddProblemOptions(*command, options->problem);
  command
      ->add_option("--guess", options->guess,
                   "Local solve from a guess: JSON of an earlier shoot, or a CSV trajectory "
                   "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2")
      ->type_name("FILE");
  command
      ->add_option("--starts", options->starts,
                   "Global search: candidate leg motions for the direct stage")
      ->default_val(shooting::kDefaultStarts);
  command
      ->add_option("--shoot-best", options->shoot_best,
                   "Global search: distinct direct solutions passed to shooting")
      ->default_val(shooting::kDefaultShootBest);
  command
      ->add_option("--energy-window", options->energy_window,
                   "Global search: shoot direct solutions within this fraction of the best")
      ->default_val(shooting::kDefaultEnergyWindow);
  command
      ->add_option("--random-starts", options->random_starts,
                   "Global search: random costate starts (-1: automatic)")
      ->default_val(-1);
  command->add_option("--seed", options->seed, "Global search: random seed")->default_val(1);
  command->add_option("--threads", options->threads, "Worker threads (both cores by default)")
      ->default_val(2);
  command->add_option("--max-seconds", options->max_seconds, "Global search: time budget");
  command
      ->add_option("--max-iterations", options->max_iterations,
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
