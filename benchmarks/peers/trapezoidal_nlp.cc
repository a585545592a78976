#include "benchmarks/peers/trapezoidal_nlp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include "nauplius/core/dual.h"
#include "nauplius/core/swimmer_model.h"

namespace nauplius::peers {

namespace {

using core::Dual;
using shooting::BoundaryConditions;
using shooting::BoundaryEquation;
constexpr double kPi = std::numbers::pi;
constexpr int kQ = 5;  // x, y, φ, θ1, θ2
constexpr int kU = 2;  // leg speeds
constexpr int kNode = kNodeVariables;
constexpr int kZ = 5;  // f depends on z = (φ, θ1, θ2, u1, u2) only

// f(q, u) = Σ u_i F_i(q) from z = (φ, θ1, θ2, u1, u2), in any scalar type.
template <typename S>
std::array<S, kQ> Dynamics(const std::array<S, kZ>& z) {
  static const core::SwimmerModel model;
  std::array<S, 6> w;
  const S theta[2] = {z[1], z[2]};
  core::BodyVelocities(model, z[0], theta, w.data());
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

// ∂f/∂z at z (5 × 5) and Σ_r w_r ∇²f_r(z) (5 × 5; the θ rows of f are linear).
std::array<std::array<double, kZ>, kQ> DynamicsJacobian(const std::array<double, kZ>& z) {
  using D = Dual<double, kZ>;
  std::array<D, kZ> zd;
  for (int j = 0; j < kZ; ++j) zd[j] = D::Variable(z[j], j);
  const std::array<D, kQ> f = Dynamics(zd);
  std::array<std::array<double, kZ>, kQ> jac;
  for (int r = 0; r < kQ; ++r) jac[r] = f[r].d;
  return jac;
}

std::array<std::array<double, kZ>, kZ> WeightedDynamicsHessian(
    const std::array<double, kZ>& z, const std::array<double, kQ>& weights) {
  using D = Dual<Dual<double, kZ>, kZ>;
  std::array<D, kZ> zd;
  for (int j = 0; j < kZ; ++j) zd[j] = D::Variable(Dual<double, kZ>::Variable(z[j], j), j);
  const std::array<D, kQ> f = Dynamics(zd);
  std::array<std::array<double, kZ>, kZ> hess{};
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < kZ; ++i) {
      for (int j = 0; j < kZ; ++j) hess[i][j] += weights[r] * f[r].d[i].d[j];
    }
  }
  return hess;
}

// What both schemes share: the variables and bounds, the start, the boundary rows (after the
// kQ·N defect rows), the cost's form and the solution read back.
class TranscriptionNlp : public Ipopt::TNLP {
 public:
  TranscriptionNlp(const TrapezoidalOptions& options, const BoundaryConditions& bc)
      : options_(options), equations_(bc.equations()), h_(options.horizon / options.intervals) {}

  TrapezoidalSolution solution;
  std::vector<double> start;

  const std::vector<BoundaryEquation>& equations() const { return equations_; }
  void SetValue(std::size_t equation, double value) { equations_[equation].value = value; }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    std::fill(x_l, x_l + n, -2e19);
    std::fill(x_u, x_u + n, 2e19);
    if (options_.box) {
      for (int k = 0; k <= N(); ++k) {
        x_l[kNode * k + 3] = 0.0;
        x_u[kNode * k + 3] = kPi;
        x_l[kNode * k + 4] = kPi;
        x_u[kNode * k + 4] = 2 * kPi;
      }
    }
    if (options_.interval_controls) {
      for (int i = 0; i < kU; ++i) x_l[kNode * N() + kQ + i] = x_u[kNode * N() + kQ + i] = 0.0;
    }
    for (int i = 0; i < kQ * N(); ++i) g_l[i] = g_u[i] = 0.0;
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      g_l[kQ * N() + j] = g_u[kQ * N() + j] = equations_[j].value;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (static_cast<Ipopt::Index>(start.size()) != n) return false;
    std::copy(start.begin(), start.end(), x);
    if (options_.interval_controls) x[kNode * N() + kQ] = x[kNode * N() + kQ + 1] = 0.0;
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& value) override {
    value = 0.0;
    for (int k = 0; k <= N(); ++k) {
      const double* u = x + kNode * k + kQ;
      value += Weight(k) * (u[0] * u[0] + u[1] * u[1]);
    }
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    std::fill(grad, grad + n, 0.0);
    for (int k = 0; k <= N(); ++k) {
      for (int i = 0; i < kU; ++i) grad[kNode * k + kQ + i] = 2 * Weight(k) * x[kNode * k + kQ + i];
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_l, const Ipopt::Number* z_u, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution.x.assign(x, x + n);
    solution.energy = obj;
    solution.touches_box = false;
    if (!options_.box) return;
    for (int k = 0; k <= N(); ++k) {
      for (int leg = 0; leg < 2; ++leg) {
        const int i = kNode * k + 3 + leg;
        const double lower = leg == 0 ? 0.0 : kPi, upper = lower + kPi;
        const bool at_lower = x[i] - lower < 1e-5 && z_l[i] > 1e-4;
        const bool at_upper = upper - x[i] < 1e-5 && z_u[i] > 1e-4;
        solution.touches_box |= at_lower || at_upper;
      }
    }
  }

 protected:
  int N() const { return options_.intervals; }
  // The cost's quadrature weight of u_k: the trapezoidal rule for node controls, h for the
  // controls of intervals 0..N−1 (u_N unused).
  double Weight(int k) const {
    if (options_.interval_controls) return k < N() ? h_ : 0.0;
    return (k == 0 || k == N()) ? h_ / 2 : h_;
  }
  void BoundaryRows(const Ipopt::Number* x, Ipopt::Number* g) const {
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      const BoundaryEquation& e = equations_[j];
      g[kQ * N() + j] = e.at_start * x[e.component] + e.at_end * x[kNode * N() + e.component];
    }
  }
  int BoundaryNonzeros() const {
    int count = 0;
    for (const BoundaryEquation& e : equations_) count += (e.at_start != 0) + (e.at_end != 0);
    return count;
  }
  void BoundaryPattern(Ipopt::Index* rows, Ipopt::Index* cols, int& e) const {
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      const BoundaryEquation& b = equations_[j];
      if (b.at_start != 0) rows[e] = kQ * N() + j, cols[e++] = b.component;
      if (b.at_end != 0) rows[e] = kQ * N() + j, cols[e++] = kNode * N() + b.component;
    }
  }
  void BoundaryValues(Ipopt::Number* values, int& e) const {
    for (const BoundaryEquation& b : equations_) {
      if (b.at_start != 0) values[e++] = b.at_start;
      if (b.at_end != 0) values[e++] = b.at_end;
    }
  }

  TrapezoidalOptions options_;
  std::vector<BoundaryEquation> equations_;
  double h_;
};

// The peer as a user of Ipopt writes it: u at the nodes, defects
// q_{k+1} − q_k − h/2 (f(q_k, u_k) + f(q_{k+1}, u_{k+1})).
class NodeControlNlp : public TranscriptionNlp {
 public:
  using TranscriptionNlp::TranscriptionNlp;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_hess,
                    IndexStyleEnum& style) override {
    n = kNode * (N() + 1);
    m = kQ * N() + int(equations_.size());
    // Per defect row: q_{k+1,r}, q_{k,r} and the 5 z's of both nodes.
    nnz_jac = kQ * N() * (2 + 2 * kZ) + BoundaryNonzeros();
    nnz_hess = (N() + 1) * (kZ * (kZ + 1) / 2);  // the lower triangle of each node's z block
    style = C_STYLE;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    std::array<double, kQ> f_next = Dynamics(NodeZ(x, 0));
    for (int k = 0; k < N(); ++k) {
      const std::array<double, kQ> f = f_next;
      f_next = Dynamics(NodeZ(x, k + 1));
      for (int r = 0; r < kQ; ++r) {
        g[kQ * k + r] = x[kNode * (k + 1) + r] - x[kNode * k + r] - h_ / 2 * (f[r] + f_next[r]);
      }
    }
    BoundaryRows(x, g);
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N(); ++k) {
        for (int r = 0; r < kQ; ++r) {
          const int row = kQ * k + r;
          rows[e] = row, cols[e++] = kNode * (k + 1) + r;
          rows[e] = row, cols[e++] = kNode * k + r;
          for (int side = 0; side < 2; ++side) {
            for (int j = 0; j < kZ; ++j) rows[e] = row, cols[e++] = ZIndex(k + side, j);
          }
        }
      }
      BoundaryPattern(rows, cols, e);
      return true;
    }
    std::vector<std::array<std::array<double, kZ>, kQ>> jac(N() + 1);
    for (int k = 0; k <= N(); ++k) jac[k] = DynamicsJacobian(NodeZ(x, k));
    for (int k = 0; k < N(); ++k) {
      for (int r = 0; r < kQ; ++r) {
        values[e++] = 1.0;
        values[e++] = -1.0;
        for (int side = 0; side < 2; ++side) {
          for (int j = 0; j < kZ; ++j) values[e++] = -h_ / 2 * jac[k + side][r][j];
        }
      }
    }
    BoundaryValues(values, e);
    return true;
  }

  // Node k's z block: obj_factor·∇²(cost) + Σ_r (−h/2)(λ_{k−1,r} + λ_{k,r}) ∇²f_r(z_k).
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    int e = 0;
    for (int k = 0; k <= N(); ++k) {
      std::array<std::array<double, kZ>, kZ> block{};
      if (values != nullptr) {
        std::array<double, kQ> weights{};
        for (int r = 0; r < kQ; ++r) {
          if (k > 0) weights[r] += -h_ / 2 * lambda[kQ * (k - 1) + r];
          if (k < N()) weights[r] += -h_ / 2 * lambda[kQ * k + r];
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
};

// The reference scheme: u_k constant on interval k (θ piecewise linear, as in the continuous
// problem's leg paths, θ_{k+1} − θ_k = h u_k exactly), defects
// q_{k+1} − q_k − h/2 (f(q_k, u_k) + f(q_{k+1}, u_k)), cost Σ_{k<N} h|u_k|². The node-control
// scheme lets u alternate from node to node at no cost in θ but with a net pose drift of order
// h per step, which its optimizer exploits next to the box (benchmarks/README.md,
// "box_quality": 144.21 at N = 200, 150.2 at N = 400 on one target); here every evaluation of f
// on an interval sees the same u.
class IntervalControlNlp : public TranscriptionNlp {
 public:
  IntervalControlNlp(const TrapezoidalOptions& options, const BoundaryConditions& bc)
      : TranscriptionNlp(options, bc) {
    BuildHessianPattern();
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_hess,
                    IndexStyleEnum& style) override {
    n = kNode * (N() + 1);
    m = kQ * N() + int(equations_.size());
    nnz_jac = kQ * N() * (2 + kInputs) + BoundaryNonzeros();
    nnz_hess = static_cast<Ipopt::Index>(hessian_rows_.size());
    style = C_STYLE;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    for (int k = 0; k < N(); ++k) {
      const std::array<double, kQ> a = Dynamics(Z(x, k, k)), b = Dynamics(Z(x, k + 1, k));
      for (int r = 0; r < kQ; ++r) {
        g[kQ * k + r] = x[kNode * (k + 1) + r] - x[kNode * k + r] - h_ / 2 * (a[r] + b[r]);
      }
    }
    BoundaryRows(x, g);
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N(); ++k) {
        const std::array<int, kInputs> in = Inputs(k);
        for (int r = 0; r < kQ; ++r) {
          const int row = kQ * k + r;
          rows[e] = row, cols[e++] = kNode * (k + 1) + r;
          rows[e] = row, cols[e++] = kNode * k + r;
          for (int j = 0; j < kInputs; ++j) rows[e] = row, cols[e++] = in[j];
        }
      }
      BoundaryPattern(rows, cols, e);
      return true;
    }
    for (int k = 0; k < N(); ++k) {
      const auto ja = DynamicsJacobian(Z(x, k, k)), jb = DynamicsJacobian(Z(x, k + 1, k));
      for (int r = 0; r < kQ; ++r) {
        values[e++] = 1.0;
        values[e++] = -1.0;
        // Inputs: (φ, θ1, θ2)_k, (φ, θ1, θ2)_{k+1}, u_k.
        for (int j = 0; j < 3; ++j) values[e++] = -h_ / 2 * ja[r][j];
        for (int j = 0; j < 3; ++j) values[e++] = -h_ / 2 * jb[r][j];
        for (int j = 3; j < kZ; ++j) values[e++] = -h_ / 2 * (ja[r][j] + jb[r][j]);
      }
    }
    BoundaryValues(values, e);
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows);
      std::copy(hessian_columns_.begin(), hessian_columns_.end(), cols);
      return true;
    }
    std::fill(values, values + hessian_rows_.size(), 0.0);
    for (int k = 0; k < N(); ++k) {
      std::array<double, kQ> weights{};
      for (int r = 0; r < kQ; ++r) weights[r] = -h_ / 2 * lambda[kQ * k + r];
      const auto ha = WeightedDynamicsHessian(Z(x, k, k), weights);
      const auto hb = WeightedDynamicsHessian(Z(x, k + 1, k), weights);
      // z = (φ, θ1, θ2, u1, u2) of each evaluation mapped onto the interval's 8 inputs.
      const int from_a[kZ] = {0, 1, 2, 6, 7}, from_b[kZ] = {3, 4, 5, 6, 7};
      double block[kInputs][kInputs] = {};
      for (int i = 0; i < kZ; ++i) {
        for (int j = 0; j < kZ; ++j) {
          block[from_a[i]][from_a[j]] += ha[i][j];
          block[from_b[i]][from_b[j]] += hb[i][j];
        }
      }
      block[6][6] += obj_factor * 2 * Weight(k);
      block[7][7] += obj_factor * 2 * Weight(k);
      for (int i = 0, e = 0; i < kInputs; ++i) {
        for (int j = 0; j <= i; ++j, ++e) values[slots_[k][e]] += block[i][j];
      }
    }
    return true;
  }

 private:
  static constexpr int kInputs = 8;  // (φ, θ1, θ2)_k, (φ, θ1, θ2)_{k+1}, u_k
  static constexpr int kPairs = kInputs * (kInputs + 1) / 2;

  // f's argument at node `node` with the control of interval `interval`.
  static std::array<double, kZ> Z(const double* x, int node, int interval) {
    const double* n = x + kNode * node;
    const double* u = x + kNode * interval + kQ;
    return {n[2], n[3], n[4], u[0], u[1]};
  }
  static std::array<int, kInputs> Inputs(int k) {
    return {ZIndex(k, 0),     ZIndex(k, 1),     ZIndex(k, 2),   ZIndex(k + 1, 0),
            ZIndex(k + 1, 1), ZIndex(k + 1, 2), kNode * k + kQ, kNode * k + kQ + 1};
  }
  // The union of the intervals' 8×8 blocks (lower triangle), each global entry once.
  void BuildHessianPattern() {
    std::map<std::pair<int, int>, Ipopt::Index> slot_of;
    slots_.resize(N());
    for (int k = 0; k < N(); ++k) {
      const std::array<int, kInputs> in = Inputs(k);
      for (int i = 0, e = 0; i < kInputs; ++i) {
        for (int j = 0; j <= i; ++j, ++e) {
          const std::pair<int, int> entry(std::max(in[i], in[j]), std::min(in[i], in[j]));
          auto [it, inserted] = slot_of.emplace(entry, Ipopt::Index(hessian_rows_.size()));
          if (inserted) {
            hessian_rows_.push_back(entry.first);
            hessian_columns_.push_back(entry.second);
          }
          slots_[k][e] = it->second;
        }
      }
    }
  }

  std::vector<Ipopt::Index> hessian_rows_, hessian_columns_;
  std::vector<std::array<Ipopt::Index, kPairs>> slots_;
};

Ipopt::SmartPtr<TranscriptionNlp> MakeNlp(const TrapezoidalOptions& options,
                                          const BoundaryConditions& bc) {
  if (options.interval_controls) return new IntervalControlNlp(options, bc);
  return new NodeControlNlp(options, bc);
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> MakeIpopt(const TrapezoidalOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  if (options.warm) {
    app->Options()->SetNumericValue("mu_init", 1e-6);
    app->Options()->SetNumericValue("bound_push", 1e-6);
    app->Options()->SetNumericValue("bound_frac", 1e-6);
  }
  if (app->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt init");
  return app;
}

double SecondsSince(std::chrono::steady_clock::time_point started) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

void Record(Ipopt::IpoptApplication& app, Ipopt::ApplicationReturnStatus status,
            TrapezoidalSolution& solution) {
  solution.status = int(status);
  solution.converged = status == Ipopt::Solve_Succeeded;
  solution.iterations = IsValid(app.Statistics()) ? app.Statistics()->IterationCount() : -1;
}

}  // namespace

Eigen::MatrixXd TrapezoidalSolution::theta() const {
  const int nodes = static_cast<int>(x.size()) / kNode;
  Eigen::MatrixXd angles(2, nodes);
  for (int k = 0; k < nodes; ++k)
    angles.col(k) = Eigen::Vector2d(x[kNode * k + 3], x[kNode * k + 4]);
  return angles;
}

std::vector<double> StartFromLegPath(const Eigen::MatrixXd& theta, const Eigen::Vector3d& pose,
                                     double horizon) {
  const int n = static_cast<int>(theta.cols()) - 1;
  if (n < 1 || theta.rows() != 2) throw std::invalid_argument("leg path must be 2 x (N+1), N >= 1");
  const double h = horizon / n;
  std::vector<double> x(kNode * (n + 1), 0.0);
  for (int k = 0; k <= n; ++k) {
    double* node = x.data() + kNode * k;
    node[2] = pose[2];
    node[3] = theta(0, k);
    node[4] = theta(1, k);
    const int a = std::max(0, k - 1), b = std::min(n, k + 1);
    for (int leg = 0; leg < 2; ++leg)
      node[5 + leg] = (theta(leg, b) - theta(leg, a)) / ((b - a) * h);
  }
  x[0] = pose[0];
  x[1] = pose[1];
  return x;
}

std::vector<double> Resample(const std::vector<double>& x, int from, int to) {
  std::vector<double> out(kNode * (to + 1));
  for (int k = 0; k <= to; ++k) {
    const double s = double(k) * from / to;
    const int i = std::min(static_cast<int>(s), from - 1);
    const double w = s - i;
    for (int j = 0; j < kNode; ++j) {
      out[kNode * k + j] = (1 - w) * x[kNode * i + j] + w * x[kNode * (i + 1) + j];
    }
  }
  return out;
}

TrapezoidalSolution SolveTrapezoidal(const BoundaryConditions& bc,
                                     const TrapezoidalOptions& options,
                                     const std::vector<double>& start) {
  const auto started = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<TranscriptionNlp> nlp = MakeNlp(options, bc);
  nlp->start = start;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = MakeIpopt(options);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  TrapezoidalSolution solution = nlp->solution;
  Record(*app, status, solution);
  solution.seconds = SecondsSince(started);
  return solution;
}

TrapezoidalSweep SweepTrapezoidal(const BoundaryConditions& bc, const TrapezoidalOptions& options,
                                  std::size_t equation, const std::vector<double>& values,
                                  const std::vector<double>& start) {
  TrapezoidalSweep sweep;
  Ipopt::SmartPtr<TranscriptionNlp> nlp = MakeNlp(options, bc);
  const auto started = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = MakeIpopt(options);
  nlp->start = start;
  for (double value : values) {
    nlp->SetValue(equation, value);  // the equation's right-hand side
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    TrapezoidalSolution solution = nlp->solution;
    Record(*app, status, solution);
    sweep.converged += solution.converged;
    sweep.problems.push_back(nlp->equations());
    sweep.solutions.push_back(solution);
    nlp->start = solution.x;
  }
  sweep.seconds = SecondsSince(started);
  return sweep;
}

}  // namespace nauplius::peers
