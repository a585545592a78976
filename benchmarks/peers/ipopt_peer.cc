// A peer of nauplius for benchmarks/peers/compare.sh: the energy-optimal stroke by a direct
// transcription with Ipopt, written the way a user of Ipopt would write it, independent of the
// library's own direct stage (shooting/search). It shares with nauplius only the problem: the
// swimmer's control fields (core/swimmer_model.h, docs/model.md §2) and the BC grammar
// (shooting/problem/boundary_conditions.h, docs/cli.md).
//
// Transcription: nodes t_k = kT/N, k = 0..N, variables (q_k, u_k) ∈ R⁵ × R²; trapezoidal
// defects q_{k+1} − q_k − h/2 (f(q_k, u_k) + f(q_{k+1}, u_{k+1})) = 0 with f(q, u) = Σ u_i F_i(q);
// cost the trapezoidal quadrature of |u|²; the BC's equations a·c(0) + b·c(T) = v as linear
// constraints; the leg box as bounds on θ with --box. Exact sparse Jacobian and Hessian of the
// Lagrangian (dual numbers, core/dual.h). Default initial guess: a circle of radius 0.5 about
// the box centre (π/2, 3π/2) in the θ-plane, `--laps` turns, body pose zero.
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
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "nauplius/core/dual.h"
#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"
#include "nauplius/shooting/problem/boundary_conditions.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace {

using nauplius::core::Dual;
using nauplius::shooting::BoundaryConditions;
using nauplius::shooting::BoundaryEquation;
constexpr double kPi = std::numbers::pi;
constexpr int kQ = 5;           // x, y, φ, θ1, θ2
constexpr int kU = 2;           // leg speeds
constexpr int kNode = kQ + kU;  // variables per node
constexpr int kZ = 5;           // f depends on z = (φ, θ1, θ2, u1, u2) only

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

// f(q, u) = Σ u_i F_i(q) from z = (φ, θ1, θ2, u1, u2), in any scalar type.
template <typename S>
std::array<S, kQ> Dynamics(const std::array<S, kZ>& z) {
  static const nauplius::core::SwimmerModel model;
  std::array<S, 6> w;
  const S theta[2] = {z[1], z[2]};
  nauplius::core::BodyVelocities(model, z[0], theta, w.data());
  return {w[0] * z[3] + w[3] * z[4], w[1] * z[3] + w[4] * z[4], w[2] * z[3] + w[5] * z[4], z[3],
          z[4]};
}

// The z of node k inside the variable vector.
std::array<double, kZ> NodeZ(const double* x, int k) {
  const double* n = x + kNode * k;
  return {n[2], n[3], n[4], n[5], n[6]};
}
// Variable index of z component j at node k.
int ZIndex(int k, int j) { return kNode * k + 2 + j; }

class StrokeNlp : public Ipopt::TNLP {
 public:
  StrokeNlp(const PeerOptions& options, const BoundaryConditions& bc)
      : options_(options), equations_(bc.equations()), h_(options.horizon / options.intervals) {}

  std::vector<double> solution;
  double objective = 0.0;
  std::vector<double> warm;  // a starting point (empty: the circle)

  const std::vector<BoundaryEquation>& equations() const { return equations_; }
  void SetValue(std::size_t equation, double value) { equations_[equation].value = value; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_hess,
                    IndexStyleEnum& style) override {
    const int N = options_.intervals;
    n = kNode * (N + 1);
    m = kQ * N + int(equations_.size());
    // Per defect row: q_{k+1,r}, q_{k,r} and the 5 z's of both nodes.
    nnz_jac = kQ * N * (2 + 2 * kZ);
    for (const BoundaryEquation& e : equations_) nnz_jac += (e.at_start != 0) + (e.at_end != 0);
    nnz_hess = (N + 1) * (kZ * (kZ + 1) / 2);  // the lower triangle of each node's z block
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (int i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    if (options_.box) {
      for (int k = 0; k <= options_.intervals; ++k) {
        x_l[kNode * k + 3] = 0.0;
        x_u[kNode * k + 3] = kPi;
        x_l[kNode * k + 4] = kPi;
        x_u[kNode * k + 4] = 2 * kPi;
      }
    }
    for (int i = 0; i < kQ * options_.intervals; ++i) g_l[i] = g_u[i] = 0.0;
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      g_l[kQ * options_.intervals + j] = g_u[kQ * options_.intervals + j] = equations_[j].value;
    }
    (void)m;
    return true;
  }

  // The circle in the θ-plane (clipped into the box when it has to be), body pose zero.
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (!warm.empty()) {
      std::copy(warm.begin(), warm.end(), x);
      return true;
    }
    const int N = options_.intervals;
    const double omega = 2 * kPi * options_.laps / options_.horizon;
    for (int k = 0; k <= N; ++k) {
      const double s = omega * h_ * k;
      double* node = x + kNode * k;
      node[0] = node[1] = node[2] = 0.0;
      node[3] = kPi / 2 + options_.radius * std::cos(s);
      node[4] = 3 * kPi / 2 + options_.radius * std::sin(s);
      node[5] = -options_.radius * omega * std::sin(s);
      node[6] = options_.radius * omega * std::cos(s);
    }
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& value) override {
    value = 0.0;
    for (int k = 0; k <= options_.intervals; ++k) {
      const double* u = x + kNode * k + kQ;
      value += Weight(k) * (u[0] * u[0] + u[1] * u[1]);
    }
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    for (int i = 0; i < n; ++i) grad[i] = 0.0;
    for (int k = 0; k <= options_.intervals; ++k) {
      for (int i = 0; i < kU; ++i) grad[kNode * k + kQ + i] = 2 * Weight(k) * x[kNode * k + kQ + i];
    }
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    const int N = options_.intervals;
    std::array<double, kQ> f_next = Dynamics(NodeZ(x, 0));
    for (int k = 0; k < N; ++k) {
      const std::array<double, kQ> f = f_next;
      f_next = Dynamics(NodeZ(x, k + 1));
      for (int r = 0; r < kQ; ++r) {
        g[kQ * k + r] = x[kNode * (k + 1) + r] - x[kNode * k + r] - h_ / 2 * (f[r] + f_next[r]);
      }
    }
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      const BoundaryEquation& e = equations_[j];
      g[kQ * N + j] = e.at_start * x[e.component] + e.at_end * x[kNode * N + e.component];
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    const int N = options_.intervals;
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N; ++k) {
        for (int r = 0; r < kQ; ++r) {
          const int row = kQ * k + r;
          rows[e] = row, cols[e++] = kNode * (k + 1) + r;
          rows[e] = row, cols[e++] = kNode * k + r;
          for (int side = 0; side < 2; ++side) {
            for (int j = 0; j < kZ; ++j) rows[e] = row, cols[e++] = ZIndex(k + side, j);
          }
        }
      }
      for (std::size_t j = 0; j < equations_.size(); ++j) {
        const BoundaryEquation& b = equations_[j];
        if (b.at_start != 0) rows[e] = kQ * N + j, cols[e++] = b.component;
        if (b.at_end != 0) rows[e] = kQ * N + j, cols[e++] = kNode * N + b.component;
      }
      return true;
    }
    std::vector<std::array<std::array<double, kZ>, kQ>> jac(N + 1);
    for (int k = 0; k <= N; ++k) jac[k] = DynamicsJacobian(NodeZ(x, k));
    for (int k = 0; k < N; ++k) {
      for (int r = 0; r < kQ; ++r) {
        values[e++] = 1.0;
        values[e++] = -1.0;
        for (int side = 0; side < 2; ++side) {
          for (int j = 0; j < kZ; ++j) values[e++] = -h_ / 2 * jac[k + side][r][j];
        }
      }
    }
    for (const BoundaryEquation& b : equations_) {
      if (b.at_start != 0) values[e++] = b.at_start;
      if (b.at_end != 0) values[e++] = b.at_end;
    }
    return true;
  }

  // Node k's z block: obj_factor·∇²(cost) + Σ_r (−h/2)(λ_{k−1,r} + λ_{k,r}) ∇²f_r(z_k).
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    const int N = options_.intervals;
    int e = 0;
    for (int k = 0; k <= N; ++k) {
      std::array<std::array<double, kZ>, kZ> block{};
      if (values != nullptr) {
        std::array<double, kQ> weights{};
        for (int r = 0; r < kQ; ++r) {
          if (k > 0) weights[r] += -h_ / 2 * lambda[kQ * (k - 1) + r];
          if (k < N) weights[r] += -h_ / 2 * lambda[kQ * k + r];
        }
        block = WeightedDynamicsHessian(NodeZ(x, k), weights);
        block[3][3] += obj_factor * 2 * Weight(k);
        block[4][4] += obj_factor * 2 * Weight(k);
      }
      for (int i = 0; i < kZ; ++i) {
        for (int j = 0; j <= i; ++j, ++e) {
          if (values == nullptr) {
            rows[e] = ZIndex(k, i);
            cols[e] = ZIndex(k, j);
          } else {
            values[e] = block[i][j];
          }
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution.assign(x, x + n);
    objective = obj;
  }

 private:
  // Trapezoidal quadrature weight of node k.
  double Weight(int k) const { return (k == 0 || k == options_.intervals) ? h_ / 2 : h_; }

  static std::array<std::array<double, kZ>, kQ> DynamicsJacobian(const std::array<double, kZ>& z) {
    using D = Dual<double, kZ>;
    std::array<D, kZ> zd;
    for (int j = 0; j < kZ; ++j) zd[j] = D::Variable(z[j], j);
    const std::array<D, kQ> f = Dynamics(zd);
    std::array<std::array<double, kZ>, kQ> jac;
    for (int r = 0; r < kQ; ++r) jac[r] = f[r].d;
    return jac;
  }

  static std::array<std::array<double, kZ>, kZ> WeightedDynamicsHessian(
      const std::array<double, kZ>& z, const std::array<double, kQ>& weights) {
    using D = Dual<Dual<double, kZ>, kZ>;
    std::array<D, kZ> zd;
    for (int j = 0; j < kZ; ++j) {
      zd[j] = D::Variable(Dual<double, kZ>::Variable(z[j], j), j);
    }
    const std::array<D, kQ> f = Dynamics(zd);
    std::array<std::array<double, kZ>, kZ> hess{};
    for (int r = 0; r < 3; ++r) {  // the θ rows of f are linear
      for (int i = 0; i < kZ; ++i) {
        for (int j = 0; j < kZ; ++j) hess[i][j] += weights[r] * f[r].d[i].d[j];
      }
    }
    return hess;
  }

  PeerOptions options_;
  std::vector<BoundaryEquation> equations_;
  double h_;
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

}  // namespace

Ipopt::SmartPtr<Ipopt::IpoptApplication> MakeIpopt() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", 3000);
  if (app->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt init");
  return app;
}

double SecondsSince(std::chrono::steady_clock::time_point started) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

int SolveOne(const PeerOptions& options, const BoundaryConditions& bc) {
  const auto started = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<StrokeNlp> nlp = new StrokeNlp(options, bc);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = MakeIpopt();
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  const double seconds = SecondsSince(started);
  const int iterations = IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : -1;
  const Accuracy a = Reintegrate(options, nlp->equations(), nlp->solution);
  std::printf(
      "{\"status\": %d, \"converged\": %s, \"iterations\": %d, \"seconds\": %.6f, \"N\": %d, "
      "\"energy\": %.12g, \"path_energy\": %.12g, \"endpoint_error\": %.3e}\n",
      int(status), status == Ipopt::Solve_Succeeded ? "true" : "false", iterations, seconds,
      options.intervals, nlp->objective, a.energy, a.endpoint_error);
  return status == Ipopt::Solve_Succeeded ? 0 : 1;
}

std::size_t VariedEquation(const PeerOptions& options, const std::vector<BoundaryEquation>& eqs) {
  for (std::size_t j = 0; j < eqs.size(); ++j) {
    if (!eqs[j].implied && eqs[j].lhs() == options.vary) return j;
  }
  throw std::invalid_argument("--vary " + options.vary + ": no such equation in --bc");
}

// The sweep: every point from the previous one's solution; the timed part is the solves only.
int SolveSweep(const PeerOptions& options, const BoundaryConditions& bc) {
  Ipopt::SmartPtr<StrokeNlp> nlp = new StrokeNlp(options, bc);
  const std::size_t varied = VariedEquation(options, nlp->equations());
  std::vector<std::vector<double>> solutions;
  std::vector<std::vector<BoundaryEquation>> problems;
  std::vector<double> energies;
  int converged = 0;
  const auto started = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = MakeIpopt();
  for (int i = 0; i <= options.steps; ++i) {
    const double value = options.from + (options.to - options.from) * i / options.steps;
    nlp->SetValue(varied, value);  // the equation's right-hand side
    nlp->warm = i > 0 ? nlp->solution : std::vector<double>{};
    converged += app->OptimizeTNLP(nlp) == Ipopt::Solve_Succeeded;
    solutions.push_back(nlp->solution);
    problems.push_back(nlp->equations());
    energies.push_back(nlp->objective);
  }
  const double seconds = SecondsSince(started);
  double worst = 0.0;
  for (std::size_t i = 0; i < solutions.size(); ++i) {
    worst = std::max(worst, Reintegrate(options, problems[i], solutions[i]).endpoint_error);
  }
  std::printf(
      "{\"points\": %d, \"converged\": %d, \"seconds\": %.6f, \"N\": %d, "
      "\"endpoint_error\": %.3e, \"energies\": [",
      options.steps + 1, converged, seconds, options.intervals, worst);
  for (std::size_t i = 0; i < energies.size(); ++i)
    std::printf("%s%.12g", i ? ", " : "", energies[i]);
  std::printf("]}\n");
  return converged == options.steps + 1 ? 0 : 1;
}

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
