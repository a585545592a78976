// `nauplius sweep`: continuation of verified extremals in the value of one boundary equation
// (CLI.md; MODEL.md §8), e.g. the energy as a function of the required rotation.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>

#include "nauplius/cli/command_support.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/cli/extremal_report.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::cli {

namespace {

struct SweepOptions {
  OutputOptions output;
  ProblemOptions problem;
  IntegrationOptions integration;
  std::string vary, from, to, method = "arclength", from_solution, csv, plot;
  int steps = 20, max_points = 0, probe_every = 5, threads = 2;
  unsigned seed = 1;
};

nlohmann::json TurningJson(const std::vector<shooting::TurningPoint>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& t : list)
    a.push_back({{"value", t.value}, {"energy", t.energy}, {"after_point", t.after_point}});
  return a;
}

void PlotSweep(const std::string& path, const std::string& vary,
               const shooting::ContinuationResult& r) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension != ".png" && extension != ".svg") {
    throw std::invalid_argument("--plot FILE must end in .png or .svg, got '" + path + "'");
  }
  double range[4] = {0.0, std::numbers::pi, std::numbers::pi, 2 * std::numbers::pi};  // the box
  const std::string curve = path + ".curve.tmp", marks = path + ".marks.tmp",
                    paths = path + ".paths.tmp", script = path + ".gp.tmp";
  {
    std::ofstream c(curve), m(marks), p(paths);
    for (const auto& point : r.points)
      c << fmt::format("{:.17g} {:.17g}\n", point.value, point.extremal.energy());
    for (const auto& f : r.folds) m << fmt::format("{:.17g} {:.17g} 1\n", f.value, f.energy);
    for (const auto& b : r.branch_points)
      m << fmt::format("{:.17g} {:.17g} 2\n", b.value, b.energy);
    m << "0 0 -1\n";  // keep the file non-empty for gnuplot
    // θ-plane paths of up to 5 points along the branch.
    const std::size_t count = std::min<std::size_t>(5, r.points.size());
    for (std::size_t j = 0; j < count; ++j) {
      const auto& point = r.points[count > 1 ? j * (r.points.size() - 1) / (count - 1) : 0];
      for (const auto& z : point.extremal.verification.states) {
        p << fmt::format("{:.10g} {:.10g}\n", z[3], z[4]);
        range[0] = std::min(range[0], z[3]), range[1] = std::max(range[1], z[3]);
        range[2] = std::min(range[2], z[4]), range[3] = std::max(range[3], z[4]);
      }
      p << fmt::format("\n\n");
    }
  }
  std::ofstream gp(script);
  gp << "set terminal "
     << (extension == ".png" ? "pngcairo size 1400,600 font ',10'" : "svg size 1400,600") << "\n"
     << "set output '" << path << "'\nset grid\nset multiplot layout 1,2\n"
     << "set title 'energy along the branch (folds: triangles, branch points: circles)'\n"
     << "set xlabel '" << vary << "'\nset ylabel 'energy'\nset key off\n"
     << "plot '" << curve << "' with linespoints lw 2 pt 7 ps 0.5, '" << marks
     << "' using 1:($3==1?$2:1/0) with points pt 9 ps 2 lc rgb 'red', '' using 1:($3==2?$2:1/0) "
        "with points pt 6 ps 2 lc rgb 'blue'\n"
     << "set title 'leg paths of sample points, box and singular lines'\nset xlabel 'theta1'\nset "
        "ylabel 'theta2'\n"
     << "set object 1 rect from 0,pi to pi,2*pi fs empty border lc rgb 'black' lw 2\nset size "
        "ratio -1\n"
     << fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", range[0] - 0.3, range[1] + 0.3,
                    range[2] - 0.3, range[3] + 0.3)
     << "s1 = 2*atan(2.0)\n"
     << "plot for [k=-3:3] x+2*pi*k lc rgb 'gray' dt 3, for [k=-3:3] x+s1+2*pi*k lc rgb 'red' dt "
        "2, "
        "for [k=-3:3] x-s1+2*pi*k lc rgb 'red' dt 2, for [i=0:4] '"
     << paths << "' index i with lines lw 2\nunset multiplot\n";
  gp.close();
  const int status = std::system(("gnuplot '" + script + "' > /dev/null 2>&1").c_str());
  for (const auto& f : {curve, marks, paths, script}) std::filesystem::remove(f);
  if (status != 0) throw std::invalid_argument("gnuplot failed for --plot '" + path + "'");
}

int RunSweep(const SweepOptions& options) {
  ResolvedProblem problem = ResolveProblem(options.problem);
  if (options.vary.empty())
    throw std::invalid_argument("--vary LHS is required (e.g. --vary \"phi(T)\")");
  const int equation = problem.problem.bc.FindEquation(options.vary);
  shooting::ContinuationOptions c;
  c.from = ParseValue(options.from, "--from");
  c.to = ParseValue(options.to, "--to");
  if (c.from == c.to) throw std::invalid_argument("--from and --to must differ");
  if (options.steps < 1) throw std::invalid_argument("--steps must be at least 1");
  if (options.max_points < 0) throw std::invalid_argument("--max-points must not be negative");
  if (options.probe_every < 0) throw std::invalid_argument("--probe-every must not be negative");
  if (options.threads < 1) throw std::invalid_argument("--threads must be at least 1");
  if (options.method == "arclength") {
    c.method = shooting::ContinuationMethod::kPseudoArclength;
  } else if (options.method == "natural") {
    c.method = shooting::ContinuationMethod::kNatural;
  } else {
    throw std::invalid_argument("--continuation must be 'arclength' or 'natural', got '" +
                                options.method + "'");
  }
  c.steps = options.steps;
  c.max_points = options.max_points;
  c.threads = options.threads;
  c.flow.integrator = options.integration.ToIntegrator();
  c.verification.rtol = c.flow.integrator.rtol / 100.0;
  c.verification.atol = c.flow.integrator.atol / 100.0;
  c.verification.require_box = problem.box;
  problem.problem.bc.SetValue(equation, c.from);

  shooting::GlobalSearchOptions search;
  search.seed = options.seed;
  search.threads = options.threads;
  search.extremal.verification = c.verification;
  search.extremal.verification.require_box = false;  // sweeps are unconstrained (see README)
  auto global = [search](const shooting::ShootingProblem& at) -> std::optional<shooting::Extremal> {
    shooting::GlobalSearchResult found = shooting::FindExtremals(at, search);
    if (found.extremals.empty()) return std::nullopt;
    return found.extremals.front();
  };
  if (options.probe_every > 0) {
    c.probe = global;
    c.probe_every = options.probe_every;
  }
  const bool tty = isatty(STDERR_FILENO);
  if (tty) {
    c.progress = [](int point, double value, double energy) {
      std::cerr << fmt::format("\r  sweep: point {:4d}  value {:.6g}  energy {:.8g}   ", point,
                               value, energy)
                << std::flush;
    };
  }
  // Start: a given solution (solved again at --from), else the global search.
  shooting::Extremal start;
  if (!options.from_solution.empty()) {
    shooting::ExtremalOptions local;
    local.shooting.flow = c.flow;
    local.verification = search.extremal.verification;
    start = shooting::SolveExtremal(problem.problem,
                                    shooting::ReadGuess(options.from_solution, problem.problem), local);
  } else {
    std::optional<shooting::Extremal> found = global(problem.problem);
    if (found) start = *found;
  }
  if (!start.converged()) {
    std::cerr << fmt::format("nauplius: no converged start extremal at {} = {:g}\n", options.vary,
                             c.from);
    return kExitNotConverged;
  }
  const shooting::ContinuationResult r =
      shooting::Continue(problem.problem, equation, start.nodes, c);
  if (tty) std::cerr << '\n';
  bool all_converged = !r.points.empty();
  for (const auto& p : r.points) all_converged &= p.extremal.converged();

  if (!options.csv.empty()) {
    std::vector<std::vector<double>> rows;
    for (const auto& p : r.points) {
      std::vector<double> row = {p.value, p.extremal.energy(), p.extremal.verification.residual,
                                 p.extremal.verification.box_violation,
                                 p.extremal.converged() ? 1.0 : 0.0};
      for (int i = 0; i < 10; ++i) row.push_back(p.extremal.nodes(i, 0));
      rows.push_back(std::move(row));
    }
    shooting::WriteCsv(options.csv,
             {"value", "energy", "residual", "box_violation", "converged", "x0", "y0", "phi0",
              "theta10", "theta20", "px0", "py0", "pphi0", "ptheta10", "ptheta20"},
             rows);
  }
  if (!options.plot.empty()) PlotSweep(options.plot, options.vary, r);
  if (!options.output.text()) {
    nlohmann::json doc;
    doc["vary"] = options.vary;
    doc["bc"] = problem.bc_text;
    doc["method"] = options.method;
    doc["points"] = nlohmann::json::array();
    for (const auto& p : r.points) {
      nlohmann::json point = ExtremalJson(problem, p.extremal, false);
      for (const char* key : {"verification", "solve", "bc", "T", "qT"}) point.erase(key);
      point["value"] = p.value;
      point["tangent_parameter"] = p.tangent_parameter;
      point["corrector_iterations"] = p.corrector_iterations;
      doc["points"].push_back(point);
    }
    doc["folds"] = TurningJson(r.folds);
    doc["branch_points"] = TurningJson(r.branch_points);
    doc["jumps"] = nlohmann::json::array();
    for (const auto& j : r.jumps) {
      doc["jumps"].push_back({{"value", j.value},
                              {"from_energy", j.from_energy},
                              {"to_energy", j.to_energy},
                              {"after_point", j.after_point}});
    }
    doc["completed"] = r.completed;
    doc["status"] = r.status;
    doc["probe_every"] = options.probe_every;
    doc["box"] = {{"imposed_in_continuation", false},
                  {"points_outside_count_as_unconverged", problem.box}};
    doc["seconds"] = r.seconds;
    doc["integrations"] = r.integrations;
    EmitJson(options.output, doc);
  } else {
    std::cout << fmt::format("{:>14} {:>16} {:>10} {:>8}  {}\n", options.vary, "energy", "residual",
                             "box", "converged");
    for (const auto& p : r.points) {
      std::cout << fmt::format("{:14.8g} {:16.10g} {:10.2e} {:8.3g}  {}\n", p.value,
                               p.extremal.energy(), p.extremal.verification.residual,
                               p.extremal.verification.box_violation,
                               p.extremal.converged() ? "yes" : "NO");
    }
    for (const auto& f : r.folds)
      std::cout << fmt::format("fold near {} = {:.8g} (energy {:.8g})\n", options.vary, f.value,
                               f.energy);
    for (const auto& b : r.branch_points)
      std::cout << fmt::format("branch point near {} = {:.8g}\n", options.vary, b.value);
    for (const auto& j : r.jumps) {
      std::cout << fmt::format(
          "jumped at {} = {:.8g} to a lower extremal found by the global search: {:.10g} -> "
          "{:.10g}\n",
          options.vary, j.value, j.from_energy, j.to_energy);
    }
    std::cout << fmt::format("{} ({} points, {:.2f} s)\n", r.status, r.points.size(), r.seconds);
  }
  return r.completed && all_converged ? kExitSuccess : kExitNotConverged;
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
          "Run the global search every N points (and at folds and branch points) and jump to a "
          "lower extremal when it finds one; 0 follows the branch only")
      ->default_val(5);
  command->add_option("--max-points", options->max_points,
                      "Stop after this many points (0: 20 x steps)");
  command->add_option("--seed", options->seed, "Seed of the global searches")->default_val(1);
  command->add_option("--threads", options->threads, "Worker threads")->default_val(2);
  command->add_option("--csv", options->csv, "Write the points to FILE")->type_name("FILE");
  command
      ->add_option("--plot", options->plot,
                   "Plot energy vs the parameter and leg paths (FILE.png|.svg)")
      ->type_name("FILE");
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunSweep(*options); });
}

}  // namespace nauplius::cli
