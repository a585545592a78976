// `nauplius shoot`: normal extremals of a boundary-value problem (docs/model.md §3, §6, §8).
// With --guess, a local solve from the guess; without, the global search (docs/cli.md).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "nauplius/cli/command_support.h"
#include "nauplius/cli/extremal_report.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/result_json.h"
#include "nauplius/shooting/io/shoot_run.h"
#include "nauplius/shooting/search/global_search.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::cli {

namespace {

struct ShootOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  std::optional<std::string> guess, csv, plot;
  shooting::GlobalSearchOptions search;
  int max_iterations = 100;
  // A documented default budget (docs/cli.md): a run never goes on unbounded by accident.
  double max_seconds = kDefaultShootSeconds;
  bool trace = false;
  bool require_local_min = false;
  bool no_second_order = false;
  double conjugate_horizon = 0.0;
};

// Every output path is checked before any computation.
void ValidateOutputs(const ShootOptions& options) {
  options.output.Validate();
  if (options.csv) shooting::ValidateOutputPath(*options.csv, "--csv");
  if (options.plot) shooting::ValidateOutputPath(*options.plot, "--plot", {".png", ".svg", ".pdf"});
}

void PrintLmProgress(int iteration, double residual) {
  std::cerr << fmt::format("\r  LM iteration {:3d}  residual {:.3e}", iteration, residual)
            << std::flush;
}

// Writes the requested outputs for the report; returns the exit status. Interrupted, the run
// still writes its JSON and CSV with the best result so far (`cut_short`), skips the figure,
// and exits 130 (docs/cli.md).
int Report(const ShootOptions& options, const shooting::ProblemSpec& spec,
           const shooting::ShootReport& report) {
  const bool interrupted = Interrupted();
  if (report.best && options.csv) WriteTrajectoryCsv(*options.csv, *report.best);
  if (report.best && options.plot && !interrupted) {
    const shooting::SecondOrder* so = report.SecondOrderOf(report.best);
    PlotExtremal(*options.plot, spec, *report.best, so ? so->scan.times : std::vector<double>{});
  }
  if (!options.output.text()) {
    EmitJson(options.output, shooting::ShootJson(spec, report));
  } else if (report.best) {
    PrintExtremal(std::cout, spec, *report.best);
    if (const shooting::SecondOrder* so = report.SecondOrderOf(report.best)) {
      std::cout << fmt::format("second order ({} test): {} — {}\n",
                               shooting::SecondOrderTestName(so->test),
                               shooting::SecondOrderVerdictName(so->verdict), so->reason);
    }
    if (report.extremals.size() > 1) {
      std::cout << fmt::format("{} distinct converged extremals (energy):",
                               report.extremals.size());
      for (const shooting::Extremal* e : report.extremals)
        std::cout << fmt::format(" {:.10g}", e->energy());
      std::cout << '\n';
    }
  }
  if (interrupted) {
    std::cerr << "nauplius: interrupted: " << report.reason << '\n';
    return kExitInterrupted;
  }
  if (!report.best || !report.best->converged() ||
      report.status == shooting::ShootStatus::kNoLocalMin) {
    std::cerr << "nauplius: " << report.reason << '\n';
    return kExitNotConverged;
  }
  return kExitSuccess;
}

std::function<void(const shooting::SearchProgress&)> SearchProgressPrinter() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](const shooting::SearchProgress& p) {
    const std::string best = p.converged > 0 ? fmt::format("{:.8g}", p.best_energy) : "-";
    // The stage's ETA is an upper bound: the stop rule usually ends the search sooner.
    std::cerr << fmt::format(
                     "\r  global search: {:<10} {} (of at most {})   converged {}   "
                     "best E {}   {:.1f} s (stage ≤ {:.0f} s more)   ",
                     p.stage, p.done, p.total, p.converged, best, p.elapsed,
                     std::max(0.0, p.stage_eta))
              << std::flush;
  };
}

int RunShoot(const ShootOptions& options) {
  ValidateOutputs(options);
  if (!(options.max_seconds >= 0.0) || !std::isfinite(options.max_seconds)) {
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  }
  // The deadline covers the whole run from here: search, local solves, verification.
  const core::StopToken stop =
      options.max_seconds > 0.0 ? RunStopToken().WithDeadline(options.max_seconds) : RunStopToken();
  const shooting::ProblemSpec spec = ResolveProblem(options.problem);
  shooting::ShootSettings settings;
  settings.integrator = options.integration.ToIntegrator();
  settings.search = options.search;
  settings.search.progress = SearchProgressPrinter();
  if (options.trace) {
    settings.search.trace = [](const std::string& line) {
      std::cerr << "  trace: " << line << '\n';
    };
  }
  settings.max_iterations = options.max_iterations;
  settings.segments_given = options.problem.segments_given;
  settings.stop = stop;
  settings.second_order = !options.no_second_order;
  settings.require_local_min = options.require_local_min;
  settings.conjugate_scan_horizon = options.conjugate_horizon;
  if (settings.require_local_min && !settings.second_order) {
    throw core::InputError(
        "--require-local-min needs the second-order test (drop --no-second-order)");
  }
  if (!(options.conjugate_horizon >= 0.0) || options.conjugate_horizon > shooting::kMaxHorizon) {
    throw core::InputError(
        fmt::format("--conjugate-horizon must be in [0, {:g}]", shooting::kMaxHorizon));
  }
  if (isatty(STDERR_FILENO)) settings.lm_progress = PrintLmProgress;
  std::optional<std::string> guess_text;
  if (options.guess) guess_text = shooting::ReadInputFile(*options.guess, "guess file");
  const auto run = shooting::RunShoot(spec, settings, guess_text,
                                      options.guess ? "guess file '" + *options.guess + "'" : "");
  if (settings.search.progress || settings.lm_progress) std::cerr << '\n';
  return Report(options, spec, run->report);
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
                   "Local solve from a guess: JSON of an earlier shoot, a CSV trajectory (with "
                   "or without costates), or a one-row CSV initial point")
      ->type_name("FILE");
  AddSearchOptions(*command, options->search);
  command->add_flag("--trace", options->trace,
                    "Global search: print each stage (candidates, solves, homotopies) to stderr");
  command
      ->add_option("--max-seconds", options->max_seconds,
                   "Hard time budget for the whole run (0: none); the best so far is returned")
      ->default_val(kDefaultShootSeconds);
  command
      ->add_option("--max-iterations", options->max_iterations,
                   "Levenberg-Marquardt iterations per local solve")
      ->default_val(100);
  command->add_flag("--require-local-min", options->require_local_min,
                    "Report the lowest extremal certified a local minimum (second-order test); "
                    "status no_local_min if none is");
  command->add_flag("--no-second-order", options->no_second_order,
                    "Skip the second-order verdicts (docs/methods.md §M8)");
  command
      ->add_option("--conjugate-horizon", options->conjugate_horizon,
                   "List conjugate times up to this time (default: T); verdicts use (0, T]")
      ->default_val(0.0);
  command->add_option("--csv", options->csv, "Write the trajectory t,q,p,u to FILE")
      ->type_name("FILE");
  command->add_option("--plot", options->plot, "Plot the extremal (FILE.png, FILE.svg or FILE.pdf)")
      ->type_name("FILE");
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunShoot(*options); });
}

}  // namespace nauplius::cli
