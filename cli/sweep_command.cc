// `nauplius sweep`: continuation of verified extremals in the value of one boundary equation
// (docs/cli.md; docs/model.md §8), e.g. the energy as a function of the required rotation.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "nauplius/cli/command_support.h"
#include "nauplius/cli/gnuplot.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/io/result_json.h"
#include "nauplius/shooting/search/sweep.h"

namespace nauplius::cli {

namespace {

struct SweepOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  std::string vary, from, to, method = "arclength";
  std::optional<std::string> from_solution, csv, plot;
  int steps = 20, max_points = 0, probe_every = 1, threads = 2;
  unsigned seed = 1;
  double max_seconds = kDefaultSweepSeconds;
  bool no_second_order = false;
};

void ValidateOutputs(const SweepOptions& options) {
  options.output.Validate();
  if (options.csv) shooting::ValidateOutputPath(*options.csv, "--csv");
  if (options.plot) shooting::ValidateOutputPath(*options.plot, "--plot", {".png", ".svg", ".pdf"});
}

// The two panels of shooting/io/figure_spec.h's sweep figure: the energy along the branch with
// folds and branch points, and the leg paths of the sample points, each named by its value.
void PlotSweep(const std::string& path, const std::string& vary,
               const shooting::ContinuationResult& r) {
  const std::string terminal = GnuplotTerminal(path, 1400, 650);
  std::string curve, marks = "0 0 -1\n";  // a mark row keeps the file non-empty
  for (const auto& point : r.points)
    curve += fmt::format("{:.17g} {:.17g}\n", point.value, point.extremal.energy());
  for (const auto& f : r.folds) marks += fmt::format("{:.17g} {:.17g} 1\n", f.value, f.energy);
  for (const auto& b : r.branch_points)
    marks += fmt::format("{:.17g} {:.17g} 2\n", b.value, b.energy);
  const std::vector<shooting::SampleLegPath> samples = shooting::SweepSampleLegPaths(r);
  LegPaths legs;
  std::string paths_plot = "plot " + LegBoxLines();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    legs.Add(samples[i].theta1, samples[i].theta2);
    paths_plot += fmt::format(", @DATA2@ index {} with lines lw 2 lc rgb '{}' title {}", i,
                              shooting::kSampleColors[i % shooting::kSweepLegPaths],
                              GnuplotQuoted(fmt::format("{} = {:.4g}", vary, samples[i].value)));
  }
  const auto& panels = shooting::SweepFigurePanels();
  std::string s =
      "set terminal " + terminal +
      "\nset output @OUTPUT@\nset encoding utf8\nset grid\nset multiplot layout 1,2 title " +
      GnuplotQuoted(
          fmt::format("sweep of {} ({})", vary, shooting::ContinuationStatusName(r.status))) +
      " noenhanced\n";
  s += PanelSetup(panels[0], vary);
  s += "plot @DATA0@ with linespoints lw 2 pt 7 ps 0.5 lc rgb '#1f77b4' title 'E'";
  if (!r.folds.empty()) {
    s += ", @DATA1@ using 1:($3==1?$2:1/0) with points pt 8 ps 2 lc rgb 'black' title " +
         GnuplotQuoted(shooting::kFoldLabel);
  }
  if (!r.branch_points.empty()) {
    s += ", @DATA1@ using 1:($3==2?$2:1/0) with points pt 4 ps 2 lc rgb 'black' title " +
         GnuplotQuoted(shooting::kBranchPointLabel);
  }
  s += "\n";
  s += PanelReset();
  s += legs.PanelCommands(panels[1].title);
  s += paths_plot + "\n";
  s += "unset multiplot\n";
  const std::string paths = legs.data();
  RenderGnuplot(path, s, {curve.empty() ? "0 0\n" : curve, marks, paths.empty() ? "0 0\n" : paths});
}

// One row per requested grid value reached (the lowest converged point found there).
void WriteGridCsv(const std::string& path, const shooting::ContinuationResult& r) {
  std::vector<std::vector<double>> rows;
  for (const auto& p : r.grid) {
    std::vector<double> row = {p.value, p.extremal.energy(), p.extremal.verification.residual,
                               p.extremal.verification.box_violation,
                               p.extremal.converged() ? 1.0 : 0.0};
    for (int i = 0; i < 10; ++i) row.push_back(p.extremal.nodes(i, 0));
    rows.push_back(std::move(row));
  }
  shooting::WriteCsv(
      path,
      {"value", "energy", "residual", "box_violation", "converged", "x_0", "y_0", "phi_0",
       "theta1_0", "theta2_0", "px_0", "py_0", "pphi_0", "ptheta1_0", "ptheta2_0"},
      rows);
}

void PrintVerdictEvents(const std::string& vary, const shooting::SweepOutcome& outcome) {
  for (const auto& e : outcome.verdict_events) {
    const std::string change = fmt::format("{} -> {}", shooting::SecondOrderVerdictName(e.before),
                                           shooting::SecondOrderVerdictName(e.after));
    if (e.located) {
      std::cout << fmt::format("verdict {} at {} = {:.10g} (bracket {:.1e}, energy {:.10g}){}\n",
                               change, vary, e.value, std::abs(e.hi - e.lo), e.energy,
                               e.at_fold ? ", at the fold" : "");
    } else {
      std::cout << fmt::format("verdict {} between {} = {:.8g} and {:.8g}: {}\n", change, vary,
                               e.from_value, e.to_value, e.note);
    }
  }
}

void PrintSweep(const std::string& vary, const shooting::ContinuationOptions& c,
                const shooting::SweepOutcome& outcome) {
  const shooting::ContinuationResult& r = outcome.result;
  std::cout << fmt::format("{:>14} {:>16} {:>10} {:>8}  {}\n", vary, "energy", "residual", "box",
                           "converged");
  for (const auto& p : r.grid) {
    std::cout << fmt::format("{:14.8g} {:16.10g} {:10.2e} {:8.3g}  {}\n", p.value,
                             p.extremal.energy(), p.extremal.verification.residual,
                             p.extremal.verification.box_violation,
                             p.extremal.converged() ? "yes" : "NO");
  }
  std::cout << fmt::format(
      "{} of {} grid values reached; the branch path has {} points "
      "(JSON \"points\")\n",
      r.grid.size(), c.steps + 1, r.points.size());
  for (const auto& f : r.folds) {
    std::cout << fmt::format("fold {} {} = {:.10g} (energy {:.10g})\n", f.located ? "at" : "near",
                             vary, f.value, f.energy);
  }
  for (const auto& b : r.branch_points) {
    std::cout << fmt::format("branch point {} {} = {:.10g}\n", b.located ? "at" : "near", vary,
                             b.value);
  }
  for (const auto& j : r.jumps) {
    if (std::isnan(j.from_energy)) {
      std::cout << fmt::format(
          "the branch gave no converged point at {} = {:.8g}; the global "
          "search gave {:.10g}\n",
          vary, j.value, j.to_energy);
      continue;
    }
    std::cout << fmt::format(
        "jumped at {} = {:.8g} to a lower extremal found by the global search: {:.10g} -> "
        "{:.10g}\n",
        vary, j.value, j.from_energy, j.to_energy);
  }
  for (const auto& e : r.structure_events) {
    std::cout << fmt::format("{} between {} = {:.8g} and {:.8g}:\n  {}\n  -> {}\n",
                             shooting::StructureEventName(e.kind), vary, e.from_value, e.to_value,
                             e.before, e.after);
  }
  PrintVerdictEvents(vary, outcome);
  std::cout << fmt::format("{} ({:.2f} s)\n", r.message, r.seconds);
}

shooting::ContinuationOptions MakeContinuationOptions(const SweepOptions& options,
                                                      const core::StopToken& stop) {
  shooting::ContinuationOptions c;
  c.from = ParseValue(options.from, "--from");
  c.to = ParseValue(options.to, "--to");
  if (options.method == "arclength") {
    c.method = shooting::ContinuationMethod::kPseudoArclength;
  } else if (options.method == "natural") {
    c.method = shooting::ContinuationMethod::kNatural;
  } else {
    throw core::InputError("--continuation must be 'arclength' or 'natural', got '" +
                           options.method + "'");
  }
  c.steps = options.steps;
  c.max_points = options.max_points;
  c.threads = options.threads;
  c.probe_every = options.probe_every;
  c.flow.integrator = options.integration.ToIntegrator();
  c.flow.integrator.stop = stop;
  c.verification = shooting::VerificationOptions::TighterThan(c.flow.integrator.rtol,
                                                              c.flow.integrator.atol, false);
  c.verification.stop = stop;
  if (isatty(STDERR_FILENO)) {
    c.progress = [](int point, double value, double energy) {
      std::cerr << fmt::format("\r  sweep: point {:4d}  value {:.6g}  energy {:.8g}   ", point,
                               value, energy)
                << std::flush;
    };
  }
  c.Validate();
  return c;
}

int RunSweep(const SweepOptions& options) {
  ValidateOutputs(options);
  if (!(options.max_seconds >= 0.0) || !std::isfinite(options.max_seconds)) {
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  }
  const core::StopToken stop =
      options.max_seconds > 0.0 ? RunStopToken().WithDeadline(options.max_seconds) : RunStopToken();
  const shooting::ProblemSpec spec = ResolveProblem(options.problem);
  if (options.vary.empty())
    throw core::InputError("--vary LHS is required (e.g. --vary \"phi(T)\")");
  shooting::SweepRequest request;
  request.equation = spec.problem.bc.FindEquation(options.vary);
  request.continuation = MakeContinuationOptions(options, stop);
  request.box = spec.box;
  request.second_order = !options.no_second_order;
  request.search.seed = options.seed;
  request.search.threads = options.threads;
  request.search.stop = stop;
  if (options.from_solution) {
    shooting::ShootingProblem at_from = spec.problem;
    at_from.bc.SetValue(request.equation, request.continuation.from);
    shooting::Guess guess = shooting::ReadGuess(*options.from_solution, at_from);
    request.start = guess.nodes;
    request.start_structure = guess.structure;
  }
  const shooting::SweepOutcome outcome = shooting::RunSweep(spec.problem, request);
  if (request.continuation.progress) std::cerr << '\n';
  // Interrupted, the points so far are still written (JSON, CSV; no figure), then exit 130.
  const bool interrupted = Interrupted();
  const shooting::ContinuationResult& r = outcome.result;
  if (outcome.started && options.csv) WriteGridCsv(*options.csv, r);
  if (outcome.started && options.plot && !interrupted) PlotSweep(*options.plot, options.vary, r);
  if (!options.output.text()) {
    nlohmann::json doc =
        shooting::SweepJson(spec, options.vary, options.method, outcome, options.probe_every);
    if (!outcome.started) {
      doc["status"] = "no_start";
      doc["reason"] = outcome.reason;
      doc["completed"] = false;
    }
    EmitJson(options.output, doc);
  } else if (outcome.started) {
    PrintSweep(options.vary, request.continuation, outcome);
  }
  if (interrupted) return kExitInterrupted;
  if (!outcome.started) {
    std::cerr << "nauplius: " << outcome.reason << '\n';
    return kExitNotConverged;
  }
  return r.completed() && outcome.all_converged() ? kExitSuccess : kExitNotConverged;
}

}  // namespace

void RegisterSweepCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<SweepOptions>();
  options->integration.rtol = shooting::kShootingRtol;
  options->integration.atol = shooting::kShootingAtol;
  CLI::App* command = app.add_subcommand(
      "sweep", "Continuation of extremals in the constant of one boundary equation");
  AddProblemOptions(*command, options->problem);
  command
      ->add_option("--vary", options->vary,
                   "Left side of the equation whose constant varies, e.g. \"phi(T)\"")
      ->type_name("LHS");
  command->add_option("--from", options->from, "First value (expression)")->required();
  command->add_option("--to", options->to, "Last value (expression)")->required();
  command->add_option("--steps", options->steps, "Resolution: steps of (to - from)/N at most")
      ->default_val(20);
  command
      ->add_option("--continuation", options->method,
                   "arclength (pseudo-arclength, default) or natural")
      ->default_val("arclength");
  command
      ->add_option("--from-solution", options->from_solution,
                   "Start from this shoot JSON instead of a global search")
      ->type_name("FILE.json");
  command
      ->add_option(
          "--probe-every", options->probe_every,
          "Run the global search at every N-th grid value (and at folds and branch points) and "
          "jump to a lower extremal when it finds one; 0 follows the branch only")
      ->default_val(1);
  command->add_option("--max-points", options->max_points,
                      "Stop after this many points (0: 20 x steps, at least 400)");
  command->add_option("--seed", options->seed, "Seed of the global searches")->default_val(1);
  command->add_flag(
      "--no-second-order", options->no_second_order,
      "Skip the second-order verdicts (docs/methods.md §M8) and their events along the branch");
  command->add_option("--threads", options->threads, "Worker threads")->default_val(2);
  command
      ->add_option("--max-seconds", options->max_seconds,
                   "Hard time budget for the whole sweep (0: none)")
      ->default_val(kDefaultSweepSeconds);
  command->add_option("--csv", options->csv, "Write one row per grid value reached to FILE")
      ->type_name("FILE");
  command
      ->add_option("--plot", options->plot,
                   "Plot energy vs the parameter and leg paths (FILE.png|.svg|.pdf)")
      ->type_name("FILE");
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunSweep(*options); });
}

}  // namespace nauplius::cli
