// `nauplius atlas`: the energy over a grid of targets by continuation between neighbours
// (docs/cli.md "atlas", docs/methods.md §M9), resumable through its output folder.
#include "nauplius/cli/atlas_command.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "nauplius/cli/command_support.h"
#include "nauplius/cli/gnuplot.h"
#include "nauplius/cli/problem_options.h"
#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/atlas_run.h"
#include "nauplius/shooting/io/files.h"

namespace nauplius::cli {

namespace {

// A round tic step (1, 2 or 5 times a power of ten) giving at most `intervals` over `span`:
// gnuplot's own choice crowded the labels of the map panel, whose axes share one scale.
double TicStep(double span, int intervals) {
  const double raw = span / intervals;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * decade >= raw) return m * decade;
  }
  return 10 * decade;
}

// At most five intervals on the longer axis, proportionally fewer (at least two) on the other.
std::string AxisTics(const char* axis, double span, double longer_span) {
  if (!(span > 0.0)) return "";
  const int intervals = std::max(2, int(std::lround(5 * span / longer_span)));
  return fmt::format("set {}tics {:.10g}\n", axis, TicStep(span, intervals));
}

// The heat map of E with contour lines, and the θ-plane paths of four points from the centre
// of the grid towards its right edge.
void PlotAtlas(const std::string& path, const shooting::AtlasProblem& p,
               const shooting::AtlasSettings& settings, const shooting::AtlasResult& r) {
  std::string map;
  for (int j = 0; j < r.ny; ++j) {
    for (int i = 0; i < r.nx; ++i) {
      const shooting::AtlasPoint& a = r.points[std::size_t(j * r.nx + i)];
      map += a.solved ? fmt::format("{:.10g} {:.10g} {:.10g}\n", a.x, a.y, a.extremal.energy())
                      : fmt::format("{:.10g} {:.10g} ?\n", a.x, a.y);
    }
    map += '\n';
  }
  LegPaths legs;
  std::string paths_plot = "plot " + LegBoxLines();
  int shown = 0, previous = -1;
  for (int eighth : {5, 6, 7, 8}) {
    const int i = std::min(r.nx - 1, eighth * (r.nx - 1) / 8), j = (r.ny - 1) / 2;
    if (i == previous) continue;  // a narrow grid: the same point twice
    previous = i;
    const shooting::AtlasPoint& a = r.points[std::size_t(j * r.nx + i)];
    paths_plot +=
        fmt::format(", @DATA1@ index {} with lines lw 2 lc rgb '{}' title '({:.3g}, {:.3g})'",
                    shown, shooting::kSampleColors[shown], a.x, a.y);
    ++shown;
    legs.Add(shooting::AtlasPointWithTrajectory(p, settings, a));
  }
  std::string s = "set terminal " + GnuplotTerminal(path, 1400, 620) +
                  "\nset output @OUTPUT@\nset encoding utf8\n";
  s += "set datafile missing '?'\nset multiplot layout 1,2\n";
  s += "set title " + GnuplotQuoted("energy over the grid: " + p.spec.bc_text) + " noenhanced\n";
  s += "set xlabel " + GnuplotQuoted(p.x.name) + " noenhanced\nset ylabel " +
       GnuplotQuoted(p.y.name) + " noenhanced\n";
  const double x_span = std::abs(r.points.back().x - r.points.front().x);
  const double y_span = std::abs(r.points.back().y - r.points.front().y);
  s += AxisTics("x", x_span, std::max(x_span, y_span)) +
       AxisTics("y", y_span, std::max(x_span, y_span));
  s += "set view map\nset size ratio -1\nset pm3d map\nset contour base\nset cntrparam levels 12\n"
       "unset clabel\nset key off\nset palette rgb 33,13,10\n";
  s += "splot @DATA0@ using 1:2:3 with pm3d, @DATA0@ using 1:2:3 with lines nosurface lc rgb "
       "'black'\n";
  s += "unset pm3d\nunset contour\nunset view\n" + PanelReset();
  s += legs.PanelCommands("leg paths at four grid points");
  s += paths_plot + "\n";
  s += "unset multiplot\n";
  RenderGnuplot(path, s, {map, legs.data()});
}

void PrintAtlas(const shooting::AtlasProblem& p, const shooting::AtlasRun& run,
                const std::string& out) {
  const shooting::AtlasResult& r = run.result;
  double low = INFINITY, high = -INFINITY;
  int solved = 0;
  for (const auto& a : r.points) {
    if (!a.solved) continue;
    ++solved;
    low = std::min(low, a.extremal.energy()), high = std::max(high, a.extremal.energy());
  }
  std::cout << fmt::format("atlas of {} over {} x {} points ({} = {:g}..{:g}, {} = {:g}..{:g})\n",
                           p.spec.bc_text, r.nx, r.ny, p.x.name, p.x.from, p.x.to, p.y.name,
                           p.y.from, p.y.to);
  std::cout << fmt::format("{}: {} of {} points converged", shooting::AtlasStatusName(r.status),
                           solved, r.points.size());
  if (solved > 0) std::cout << fmt::format(", energy {:.10g} .. {:.10g}", low, high);
  std::cout << '\n';
  std::cout << fmt::format(
      "{} sites{}, {} tiles ({} from the log), {} rounds; {} global searches, "
      "{} neighbour continuations, {} improvements; {:.1f} s (thread-seconds: "
      "searches {:.0f}, continuations {:.0f})\n",
      r.sites, r.rotation_reduced ? " (one per distance: rotations)" : "", r.tiles, r.tiles_resumed,
      r.rounds, r.searches, r.neighbour_solves, r.improvements, r.seconds, r.search_seconds,
      r.continuation_seconds);
  if (run.dropped_records > 0) {
    std::cout << fmt::format("{} torn or unusable log lines dropped (their work was redone)\n",
                             run.dropped_records);
  }
  if (!out.empty())
    std::cout << fmt::format("written: {0}/atlas.csv, {0}/atlas.json, {0}/extremals/\n", out);
  std::cout << r.message << '\n';
}

std::function<void(const shooting::AtlasProgress&)> ProgressPrinter() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](const shooting::AtlasProgress& p) {
    const std::string eta = p.eta_seconds >= 0.0 ? fmt::format("{:.0f} s", p.eta_seconds) : "-";
    std::cerr << fmt::format(
                     "\r  atlas: {} {}/{}   sites solved {}/{}   elapsed {:.0f} s   ETA {}   ",
                     p.stage, p.done, p.total, p.solved_sites, p.sites, p.seconds, eta)
              << std::flush;
  };
}

}  // namespace

int RunAtlasCommand(const AtlasCommandOptions& options, shooting::AtlasCluster* cluster) {
  const bool lead = !cluster || cluster->rank() == 0;
  options.output.Validate();
  if (options.plot) shooting::ValidateOutputPath(*options.plot, "--plot", {".png", ".svg", ".pdf"});
  if (options.problem.case_given)
    throw core::InputError("atlas takes --bc TEXT with the axis names as values, not --case");
  if (!options.problem.bc_given ||
      options.problem.bc.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw core::InputError(
        "--bc TEXT is required, e.g. --bc \"x(T)=X, y(T)=Y, phi(T)=phi(0), stroke\"");
  }
  if (options.grid.empty())
    throw core::InputError("--grid is required, e.g. --grid \"X=-1:1:41, Y=-1:1:41\"");
  if (!(options.max_seconds >= 0.0) || !std::isfinite(options.max_seconds)) {
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  }
  const core::StopToken stop =
      options.max_seconds > 0.0 ? RunStopToken().WithDeadline(options.max_seconds) : RunStopToken();
  const shooting::AtlasProblem problem =
      shooting::ResolveAtlasProblem(ProblemRequestOf(options.problem), options.grid);
  shooting::AtlasSettings settings;
  settings.shoot.integrator = options.integration.ToIntegrator();
  settings.shoot.search = options.search;
  settings.shoot.max_iterations = options.max_iterations;
  settings.shoot.segments_given = options.problem.segments_given;
  settings.shoot.stop = stop;
  settings.atlas.tile = options.tile;
  settings.atlas.check_spacing = options.check_every;
  settings.atlas.threads = options.search.threads;
  settings.atlas.max_rounds = options.max_rounds;
  settings.atlas.use_rotation = !options.no_rotation;
  settings.atlas.progress = lead ? ProgressPrinter() : nullptr;
  settings.atlas.cluster = cluster;
  settings.second_order = options.second_order;
  settings.out_dir = options.out.value_or("");
  const auto run = shooting::RunAtlasInFolder(problem, settings);
  if (settings.atlas.progress) std::cerr << '\n';
  if (!lead) return Interrupted() ? kExitInterrupted : kExitSuccess;  // rank 0 reports
  const bool interrupted = Interrupted();
  if (options.plot && !interrupted) PlotAtlas(*options.plot, problem, settings, run->result);
  if (!options.output.text()) {
    EmitJson(options.output, shooting::AtlasJson(problem, *run, settings.out_dir));
  } else {
    PrintAtlas(problem, *run, settings.out_dir);
  }
  if (interrupted) {
    std::cerr << "nauplius: interrupted: " << run->result.message << '\n';
    return kExitInterrupted;
  }
  if (run->result.status != shooting::AtlasStatus::kCompleted) {
    std::cerr << "nauplius: " << run->result.message << '\n';
    return kExitNotConverged;
  }
  return kExitSuccess;
}

void AddAtlasOptions(CLI::App& command_app, AtlasCommandOptions& atlas_options) {
  CLI::App* command = &command_app;
  AtlasCommandOptions* options = &atlas_options;
  options->integration.rtol = shooting::kShootingRtol;
  options->integration.atol = shooting::kShootingAtol;
  AddProblemOptions(*command, options->problem);
  command
      ->add_option("--grid", options->grid,
                   "The two axes named in --bc: \"X=FROM:TO:COUNT, Y=FROM:TO:COUNT\"")
      ->type_name("TEXT");
  command
      ->add_option("--out", options->out,
                   "Folder for atlas.log (resumable), atlas.csv, atlas.json and extremals/")
      ->type_name("DIR");
  command
      ->add_option("--tile", options->tile, "Tile edge in grid points (one global search per tile)")
      ->default_val(shooting::kDefaultAtlasTile);
  command
      ->add_option("--check-every", options->check_every,
                   "The global search also checks every K-th site of a tile along each axis "
                   "(1: every site; 0: only each tile's seed)")
      ->default_val(shooting::kDefaultAtlasCheckSpacing);
  command
      ->add_option("--max-rounds", options->max_rounds,
                   "Rounds that pass lower branches across tiles (0: none)")
      ->default_val(100);
  command->add_flag("--no-rotation", options->no_rotation,
                    "Solve every point, even where rotations of the plane make distances enough");
  command->add_flag("--second-order", options->second_order,
                    "Second-order verdict of every point (docs/methods.md §M8)");
  AddSearchOptions(*command, options->search);
  command
      ->add_option("--max-iterations", options->max_iterations,
                   "Levenberg-Marquardt iterations per local solve")
      ->default_val(100);
  command
      ->add_option("--max-seconds", options->max_seconds,
                   "Time budget for the whole run (0: none); what is done is kept in --out")
      ->default_val(kDefaultSweepSeconds);
  command
      ->add_option("--plot", options->plot,
                   "Heat map and leg paths (FILE.png, FILE.svg or FILE.pdf)")
      ->type_name("FILE");
  AddIntegrationOptions(*command, options->integration);
  AddOutputOptions(*command, options->output);
}

void RegisterAtlasCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<AtlasCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "atlas", "The energy over a grid of targets, by continuation between neighbours (resumable)");
  AddAtlasOptions(*command, *options);
  command->callback([options, &exit_status] { exit_status = RunAtlasCommand(*options, nullptr); });
}

}  // namespace nauplius::cli
