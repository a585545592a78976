#include "nauplius/cli/problem_options.h"

#include "nauplius/core/errors.h"

namespace nauplius::cli {

void AddProblemOptions(CLI::App& command, ProblemOptions& options) {
  command
      .add_option_function<std::string>(
          "--case",
          [&options](const std::string& name) {
            options.case_name = name;
            options.case_given = true;
          },
          "Reference problem from the examples (a, d, i, j, elastica, rotation, ...)")
      ->type_name("NAME");
  command
      .add_option_function<std::string>(
          "--bc",
          [&options](const std::string& text) {
            options.bc = text;
            options.bc_given = true;
          },
          "Boundary conditions, e.g. \"x(T)=0.1, y(T)=0.1, stroke\" (docs/cli.md)")
      ->type_name("TEXT");
  command.add_option("--T", options.horizon, "Time horizon (expression; default 2*pi)");
  command.add_flag_function(
      "--box,!--no-box", [&options](std::int64_t count) { options.box = count > 0; },
      "Impose the leg box 0 <= theta1 <= pi <= theta2 <= 2*pi (default: the case's setting, "
      "else off)");
  command
      .add_option_function<int>(
          "--nodes",
          [&options](int segments) {
            options.segments = segments;
            options.segments_given = true;
          },
          "Number of shooting segments K (default: with shoot --guess a JSON guess's own equal "
          "grid, else "
          "chosen from the problem, at least 20; refined when a solve ends close to convergence)")
      ->type_name("K");
  command.add_option("--examples", options.examples, "Folder of the case files")->type_name("DIR");
}

shooting::ProblemSpec ResolveProblem(const ProblemOptions& options) {
  if (options.case_given == options.bc_given) {
    throw core::InputError("give exactly one of --case NAME and --bc TEXT");
  }
  if (options.bc_given && options.bc.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw core::InputError("--bc: empty boundary conditions (give at least one equation)");
  }
  if (options.case_given && options.case_name.empty()) throw core::InputError("--case: empty name");
  return shooting::ResolveProblem(ProblemRequestOf(options));
}

shooting::ProblemRequest ProblemRequestOf(const ProblemOptions& options) {
  shooting::ProblemRequest request;
  request.case_name = options.case_name;
  request.bc = options.bc;
  request.horizon = options.horizon;
  request.box = options.box;
  request.segments = options.segments;
  request.examples_directory =
      options.examples.empty() ? shooting::DefaultExamplesDirectory() : options.examples;
  return request;
}

void AddSearchOptions(CLI::App& command, shooting::GlobalSearchOptions& search) {
  command.add_option("--starts", search.starts, "Global search: candidate leg motions")
      ->default_val(shooting::kDefaultStarts);
  command
      .add_option("--shoot-best", search.shoot_best,
                  "Global search: distinct direct solutions passed to shooting")
      ->default_val(shooting::kDefaultShootBest);
  command
      .add_option("--energy-window", search.energy_window,
                  "Global search: shoot direct solutions within this fraction of the best")
      ->default_val(shooting::kDefaultEnergyWindow);
  command
      .add_option("--random-starts", search.random_costate_starts,
                  "Global search: random costate starts (-1: automatic)")
      ->default_val(-1);
  command.add_option("--seed", search.seed, "Global search: random seed")->default_val(1);
  command.add_option("--threads", search.threads, "Worker threads (both cores by default)")
      ->default_val(2);
}

}  // namespace nauplius::cli
