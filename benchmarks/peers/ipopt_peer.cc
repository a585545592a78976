// A peer of nauplius for benchmarks/peers/compare.sh: the energy-optimal stroke by a direct
// transcription with Ipopt, written the way a user of Ipopt would write it, independent of the
// library's own direct stage (shooting/search). It shares with nauplius only the problem: the
// swimmer's control fields (core/swimmer_model.h, docs/model.md §2) and the BC grammar
// (shooting/problem/boundary_conditions.h, docs/cli.md).
//
// Transcription: trapezoidal_nlp.h (nodes t_k = kT/N with (q_k, u_k), trapezoidal defects, exact
// sparse derivatives, the leg box as bounds with --box). Default initial guess: a circle of
// radius `--radius` (0.5) about the box centre (π/2, 3π/2) in the θ-plane, `--laps` turns, body
// pose zero.
//
// Output (one JSON object on stdout): Ipopt's status and iterations, the transcription's energy,
// the solve's seconds, and the accuracy of the returned control: the leg path through the
// nodes' θ (piecewise linear, which the trapezoidal θ-defects make exact) re-integrated with
// the prescribed-stroke integrator at rtol 1e-12, its energy and the largest residual of the
// BC's equations at its end.
//
//   ipopt_peer --bc "x(T)=0.1, y(T)=0.1, stroke" [--T 2*pi] [--N 200] [--box] [--laps 1]
//
// A sweep, as a user of Ipopt would run one: `--vary "x(T)" --from A --to B --steps S` solves
// the S + 1 problems with that BC value on an even grid in one process, each started from the
// previous point's solution (primal warm start; the first from the circle), and prints the
// total seconds, how many converged, and the energies and endpoint errors point by point.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "benchmarks/peers/trapezoidal_nlp.h"
#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"
#include "nauplius/shooting/problem/boundary_conditions.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace {

using nauplius::shooting::BoundaryConditions;
using nauplius::shooting::BoundaryEquation;
constexpr double kPi = std::numbers::pi;
constexpr int kNode = nauplius::peers::kNodeVariables;

struct PeerOptions {
  std::string bc;
  double horizon = 2 * kPi;
  int intervals = 200;
  bool box = false;
  double laps = 1.0;
  double radius = 0.5;
  std::string vary;  // a sweep over this BC value (an equation's left-hand side, e.g. "x(T)")
  double from = 0.0, to = 0.0;
  int steps = 0;
};

PeerOptions ParseArguments(int argc, char** argv) {
  PeerOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--box") {
      options.box = true;
      continue;
    }
    if (i + 1 >= argc) throw std::invalid_argument("missing value after " + flag);
    const std::string value = argv[++i];
    if (flag == "--bc")
      options.bc = value;
    else if (flag == "--T")
      options.horizon = nauplius::shooting::EvaluateExpression(value);
    else if (flag == "--N")
      options.intervals = std::stoi(value);
    else if (flag == "--laps")
      options.laps = std::stod(value);
    else if (flag == "--radius")
      options.radius = std::stod(value);
    else if (flag == "--vary")
      options.vary = value;
    else if (flag == "--from")
      options.from = nauplius::shooting::EvaluateExpression(value);
    else if (flag == "--to")
      options.to = nauplius::shooting::EvaluateExpression(value);
    else if (flag == "--steps")
      options.steps = std::stoi(value);
    else
      throw std::invalid_argument("unknown argument " + flag);
  }
  if (options.bc.empty()) throw std::invalid_argument("--bc is required");
  if (options.intervals < 2 || options.intervals > 100000)
    throw std::invalid_argument("--N must be in 2..100000");
  if (!(options.horizon > 0)) throw std::invalid_argument("--T must be positive");
  if (!options.vary.empty() && (options.steps < 1 || options.steps > 10000))
    throw std::invalid_argument("--steps must be in 1..10000 with --vary");
  return options;
}

// The returned control's leg path re-integrated tightly: its energy and the largest residual
// of the BC's equations at the integrated end.
struct Accuracy {
  double energy = 0.0;
  double endpoint_error = 0.0;
};

Accuracy Reintegrate(const PeerOptions& options, const std::vector<BoundaryEquation>& equations,
                     const std::vector<double>& x) {
  const int N = options.intervals;
  nauplius::hamiltonian::LegPath path;
  path.times.resize(N + 1);
  path.angles.resize(N + 1, 2);
  for (int k = 0; k <= N; ++k) {
    path.times(k) = options.horizon * k / N;
    path.angles(k, 0) = x[kNode * k + 3];
    path.angles(k, 1) = x[kNode * k + 4];
  }
  nauplius::hamiltonian::IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const nauplius::hamiltonian::StrokeResult r = nauplius::hamiltonian::SimulateStroke(
      nauplius::core::SwimmerModel{}, path, Eigen::Vector3d(x[0], x[1], x[2]), tight);
  Accuracy a;
  a.energy = r.energy;
  for (const BoundaryEquation& e : equations) {
    const double residual =
        e.at_start * x[e.component] + e.at_end * r.q_final(e.component) - e.value;
    a.endpoint_error = std::max(a.endpoint_error, std::abs(residual));
  }
  return a;
}

// The default start: a circle of radius `radius` about the box centre (π/2, 3π/2), `laps` turns,
// body pose zero.
std::vector<double> CircleStart(const PeerOptions& options) {
  const int N = options.intervals;
  Eigen::MatrixXd theta(2, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double s = 2 * kPi * options.laps * k / N;
    theta(0, k) = kPi / 2 + options.radius * std::cos(s);
    theta(1, k) = 3 * kPi / 2 + options.radius * std::sin(s);
  }
  return nauplius::peers::StartFromLegPath(theta, Eigen::Vector3d::Zero(), options.horizon);
}

nauplius::peers::TrapezoidalOptions TranscriptionOptions(const PeerOptions& options) {
  nauplius::peers::TrapezoidalOptions t;
  t.horizon = options.horizon;
  t.intervals = options.intervals;
  t.box = options.box;
  return t;
}

int SolveOne(const PeerOptions& options, const BoundaryConditions& bc) {
  const nauplius::peers::TrapezoidalSolution s =
      nauplius::peers::SolveTrapezoidal(bc, TranscriptionOptions(options), CircleStart(options));
  const Accuracy a = Reintegrate(options, bc.equations(), s.x);
  std::printf(
      "{\"status\": %d, \"converged\": %s, \"iterations\": %d, \"seconds\": %.6f, \"N\": %d, "
      "\"energy\": %.12g, \"path_energy\": %.12g, \"endpoint_error\": %.3e}\n",
      s.status, s.converged ? "true" : "false", s.iterations, s.seconds, options.intervals,
      s.energy, a.energy, a.endpoint_error);
  return s.converged ? 0 : 1;
}

std::size_t VariedEquation(const PeerOptions& options, const std::vector<BoundaryEquation>& eqs) {
  for (std::size_t j = 0; j < eqs.size(); ++j) {
    if (!eqs[j].implied && eqs[j].lhs() == options.vary) return j;
  }
  throw std::invalid_argument("--vary " + options.vary + ": no such equation in --bc");
}

// The sweep: every point from the previous one's solution; the timed part is the solves only.
int SolveSweep(const PeerOptions& options, const BoundaryConditions& bc) {
  const std::size_t varied = VariedEquation(options, bc.equations());
  std::vector<double> values;
  for (int i = 0; i <= options.steps; ++i) {
    values.push_back(options.from + (options.to - options.from) * i / options.steps);
  }
  const nauplius::peers::TrapezoidalSweep sweep = nauplius::peers::SweepTrapezoidal(
      bc, TranscriptionOptions(options), varied, values, CircleStart(options));
  double worst = 0.0;
  for (std::size_t i = 0; i < sweep.solutions.size(); ++i) {
    worst = std::max(worst,
                     Reintegrate(options, sweep.problems[i], sweep.solutions[i].x).endpoint_error);
  }
  std::printf(
      "{\"points\": %d, \"converged\": %d, \"seconds\": %.6f, \"N\": %d, "
      "\"endpoint_error\": %.3e, \"energies\": [",
      options.steps + 1, sweep.converged, sweep.seconds, options.intervals, worst);
  for (std::size_t i = 0; i < sweep.solutions.size(); ++i)
    std::printf("%s%.12g", i ? ", " : "", sweep.solutions[i].energy);
  std::printf("]}\n");
  return sweep.converged == options.steps + 1 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const PeerOptions options = ParseArguments(argc, argv);
    const BoundaryConditions bc = BoundaryConditions::Parse(options.bc);
    return options.vary.empty() ? SolveOne(options, bc) : SolveSweep(options, bc);
  } catch (const std::exception& e) {
    std::cerr << "ipopt_peer: error: " << e.what() << "\n";
    return 2;
  }
}
