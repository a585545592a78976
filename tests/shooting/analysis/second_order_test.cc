// Second-order verdicts (docs/methods.md §M8) against independent computations: conjugate
// times against finite-difference Jacobians of the plain flow and against the sign change of
// the direct transcription's reduced Hessian, the reduced second variation against second
// differences of re-solved energies, and every verdict against descent of the direct
// transcription started from the extremal perturbed by 1e-2 and against the inertia of its
// reduced Hessian at N = 200 and 400 (docs/methods.md §M8, "The direct cross-check").
#include "nauplius/shooting/analysis/second_order.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/analysis/elastica_fit.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/global_search.h"
#include "tests/shooting/reference_extremals.h"

namespace nauplius::shooting {
namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

Extremal SolveReference(const std::string& name) {
  const auto reference = testing::FindReference(name);
  ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
  return SolveExtremal(problem,
                       NodesFromTrajectory(problem, reference.times, reference.states, true));
}

// All of q(0) and q(T) fixed at the values of the flow from z0 over [0, horizon].
std::string FixedEndpointText(const Vector10& z0, const Vector10& zT) {
  std::string text;
  for (int c = 0; c < 5; ++c) {
    text += fmt::format("{}(0)={:.17g}, {}(T)={:.17g}, ", ComponentName(c), z0[c], ComponentName(c),
                        zT[c]);
  }
  return text.substr(0, text.size() - 2);
}

// z(t1) from z(t0) (t1 < t0 allowed) at rtol 1e-13.
Vector10 Flow(const Vector10& z0, double t1, double t0 = 0.0) {
  hamiltonian::FlowOptions options;
  options.integrator.rtol = 1e-13;
  options.integrator.atol = 1e-15;
  hamiltonian::NormalFlow flow(core::SwimmerModel{2}, options);
  Eigen::VectorXd z = z0;
  EXPECT_TRUE(flow.Propagate(t0, t1, z).ok());
  return z;
}

// det ∂q(t)/∂p(0) by central differences of the plain flow (no variational equations).
double FiniteDifferenceDeterminant(const Vector10& z0, double t) {
  Eigen::Matrix<double, 5, 5> x;
  for (int j = 0; j < 5; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(z0[5 + j]));
    Vector10 plus = z0, minus = z0;
    plus[5 + j] += h;
    minus[5 + j] -= h;
    x.col(j) = (Flow(plus, t).head<5>() - Flow(minus, t).head<5>()) / (2 * h);
  }
  return x.determinant();
}

double BisectDeterminant(const Vector10& z0, double lo, double hi) {
  double f_lo = FiniteDifferenceDeterminant(z0, lo);
  EXPECT_LT(f_lo * FiniteDifferenceDeterminant(z0, hi), 0.0) << "no sign change in the bracket";
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi), f_mid = FiniteDifferenceDeterminant(z0, mid);
    if ((f_mid < 0) == (f_lo < 0)) {
      lo = mid;
      f_lo = f_mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// The extremal's leg angles on the direct grid, plus a smooth perturbation of size 1e-2.
Eigen::MatrixXd PerturbedLegPath(const Extremal& extremal, double horizon, int intervals,
                                 unsigned seed) {
  const auto& times = extremal.verification.times;
  const auto& states = extremal.verification.states;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double c[2][3];
  for (auto& leg : c)
    for (double& v : leg) v = normal(rng);
  Eigen::MatrixXd theta(2, intervals + 1);
  std::size_t j = 0;
  for (int k = 0; k <= intervals; ++k) {
    const double t = horizon * k / intervals;
    while (j + 2 < times.size() && times[j + 1] < t) ++j;
    const double w = times[j + 1] > times[j] ? (t - times[j]) / (times[j + 1] - times[j]) : 0.0;
    for (int leg = 0; leg < 2; ++leg) {
      double bump = 0.0;
      for (int m = 0; m < 3; ++m)
        bump += c[leg][m] * std::sin((m + 1) * std::numbers::pi * t / horizon);
      theta(leg, k) = (1 - w) * states[j][3 + leg] + w * states[j + 1][3 + leg] + 1e-2 * bump;
    }
  }
  return theta;
}

// Leg angles (2 × (N+1)) moved 1e-6 inside the box, where the interior-point method must start.
Eigen::MatrixXd StrictlyInsideTheBox(Eigen::MatrixXd theta) {
  constexpr double kPi = std::numbers::pi, kInside = 1e-6;
  theta.row(0) = theta.row(0).cwiseMax(kInside).cwiseMin(kPi - kInside);
  theta.row(1) = theta.row(1).cwiseMax(kPi + kInside).cwiseMin(2 * kPi - kInside);
  return theta;
}

// The lowest direct energy (N = 200) reached from three perturbed copies of the extremal; with
// the box, by the interior-point method with the box as bounds, each copy moved 1e-6 inside it.
double DescentEnergy(const ShootingProblem& problem, const Extremal& extremal, bool box) {
  DirectOptions options;
  options.intervals = 200;
  options.max_iterations = box ? 500 : 200;
  options.box = box;
  if (box) options.method = DirectMethod::kIpopt;
  double lowest = std::numeric_limits<double>::infinity();
  for (unsigned seed : {1u, 2u, 3u}) {
    Eigen::MatrixXd theta = PerturbedLegPath(extremal, problem.horizon, options.intervals, seed);
    if (box) theta = StrictlyInsideTheBox(theta);
    const DirectSolution direct =
        SolveDirect(problem, theta, extremal.nodes.col(0).head<3>(), options);
    if (direct.feasible) lowest = std::min(lowest, direct.energy);
  }
  return lowest;
}

// Independent classification: a saddle lets the direct method descend clearly below the
// extremal's energy; from a minimum it comes back to it (within its discretization error).
void ExpectDescentAgrees(const ShootingProblem& problem, const Extremal& extremal,
                         SecondOrderVerdict verdict, const std::string& what, bool box = false) {
  const double descended = DescentEnergy(problem, extremal, box);
  ASSERT_TRUE(std::isfinite(descended)) << what << ": no feasible direct solution";
  const double relative = (descended - extremal.energy()) / extremal.energy();
  std::cout << fmt::format("{}: descent from 1e-2 ends {:.3e} relative to the extremal\n", what,
                           relative);
  if (verdict == SecondOrderVerdict::kNotMin) {
    EXPECT_LT(relative, -1e-2) << what << ": the direct method did not descend";
  } else {
    EXPECT_GT(relative, -2e-3) << what << ": the direct method descended below a local minimum";
  }
}

// The direct transcription of direct_transcription.h as a nonlinear program of its own —
// unknowns v = (θ at N + 1 equal nodes, x0, y0, φ0), cost Σ|θ_{k+1} − θ_k|²/h, RK4 pose, the
// BC's boundary equations as constraints — at its KKT point next to an extremal (Newton on the
// KKT system from the extremal sampled at the nodes), and the inertia of its reduced Hessian
// there: the Lagrangian's second derivative on the tangent space of the constraints, exact
// symmetries of the transcription quotiented. A discretize-then-optimize second-order test,
// independent of the Jacobi fields; eigenvalues in the L2 metric of δθ (h per node), so that
// they converge as N grows.
struct DirectSecondOrder {
  double smallest = 0.0;  // the smallest eigenvalue
  double nearest_zero = 0.0;
  int negative = 0;
  int quotiented = 0;
  double kkt_residual = 0.0;
  double held_multiplier = 0.0;  // the smallest multiplier of a held node (≥ 0 at a KKT point)
  int held = 0;
};

// An orthonormal basis of the null space of `a` (rows: constraints).
Eigen::MatrixXd NullSpace(const Eigen::MatrixXd& a) {
  if (a.rows() == 0) return Eigen::MatrixXd::Identity(a.cols(), a.cols());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const double largest = svd.singularValues().size() ? svd.singularValues()[0] : 0.0;
  const int rank = int((svd.singularValues().array() > 1e-10 * largest).count());
  return svd.matrixV().rightCols(a.cols() - rank);
}

// With the box (docs/methods.md (M8.7)): the transcription's own active set — the nodes where
// the interior-point solution of the box transcription (started from the extremal sampled at
// the grid, moved 1e-6 inside the box) rests on a face with a multiplier above 1e-6 — held
// there by equality constraints θ_leg = bound, and the start of the Newton iteration: that
// solution. Nodes with a vanishing multiplier are left free (a half-space, on which the
// quadratic form has the sign it has on the whole space). Reading the active set off the
// extremal instead is wrong by up to a node at each junction: measured on the rotation, the
// smallest eigenvalue then converges only like h and has the wrong sign at N = 200 and 400.
struct HeldNode {
  int node = 0;
  Face face;
};

std::vector<HeldNode> DiscreteActiveSet(const ShootingProblem& problem, int intervals,
                                        Eigen::VectorXd& v) {
  std::vector<HeldNode> held;
  Eigen::MatrixXd theta(2, intervals + 1);
  for (int k = 0; k <= intervals; ++k) theta.col(k) = v.segment<2>(2 * k);
  theta = StrictlyInsideTheBox(theta);
  DirectOptions options;
  options.intervals = intervals;
  options.box = true;
  options.method = DirectMethod::kIpopt;
  options.max_iterations = 500;
  const DirectSolution direct = SolveDirect(problem, theta, v.tail<3>(), options);
  EXPECT_TRUE(direct.converged) << "the box transcription at N = " << intervals;
  for (int k = 0; k <= intervals; ++k) {
    for (int leg = 0; leg < 2; ++leg) {
      v[2 * k + leg] = direct.q(3 + leg, k);
      if (direct.on_face(leg, k) && std::abs(direct.bound_multipliers(leg, k)) > 1e-6) {
        Face face{leg, false};
        face.upper = std::abs(direct.q(3 + leg, k) - face.bound()) >= 1e-3;
        held.push_back({k, face});
      }
    }
  }
  v.tail<3>() = direct.q.col(0).head<3>();
  return held;
}

DirectSecondOrder DirectReducedHessian(const ShootingProblem& problem, const Extremal& extremal,
                                       int intervals) {
  const int n = 2 * (intervals + 1) + 3, pose = n - 3;
  const double h = problem.horizon / intervals;
  Eigen::VectorXd v(n);
  const auto& times = extremal.verification.times;
  const auto& states = extremal.verification.states;
  std::size_t j = 0;
  for (int k = 0; k <= intervals; ++k) {
    const double t = h * k;
    while (j + 2 < times.size() && times[j + 1] < t) ++j;
    const double w = std::clamp((t - times[j]) / (times[j + 1] - times[j]), 0.0, 1.0);
    for (int leg = 0; leg < 2; ++leg)
      v[2 * k + leg] = (1 - w) * states[j][3 + leg] + w * states[j + 1][3 + leg];
  }
  v.tail<3>() = extremal.nodes.col(0).head<3>();
  // The boundary equations a·q(0) + b·q(T) = rhs (the BC rows without transversality).
  const BoundarySystem system = problem.bc.System();
  std::vector<int> rows;
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) rows.push_back(r);
  }
  const std::vector<HeldNode> held = extremal.structure.unconstrained()
                                         ? std::vector<HeldNode>{}
                                         : DiscreteActiveSet(problem, intervals, v);
  const int m = int(rows.size() + held.size());
  Eigen::MatrixXd energy = Eigen::MatrixXd::Zero(n, n), metric = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < intervals; ++k) {
    for (int leg = 0; leg < 2; ++leg) {
      const int a = 2 * k + leg, b = a + 2;
      energy(a, a) += 2 / h, energy(b, b) += 2 / h, energy(a, b) -= 2 / h, energy(b, a) -= 2 / h;
    }
  }
  for (int i = 0; i < pose; ++i) metric(i, i) = h;
  // ∂q(0)/∂v and ∂q(T)/∂v: q(0) = (x0, y0, φ0, θ_0), q(T) = (pose_N(v), θ_N).
  auto linearize = [&](const Eigen::VectorXd& lambda, Eigen::VectorXd& c, Eigen::MatrixXd& jac,
                       Eigen::MatrixXd& hessian) {
    Eigen::Vector3d nu = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < rows.size(); ++i)
      nu += lambda[i] * system.end.row(rows[i]).head<3>().transpose();
    const FinalPoseDerivatives end = FinalPoseWithDerivatives(v, problem.horizon, nu);
    Eigen::MatrixXd start_q = Eigen::MatrixXd::Zero(5, n), end_q = Eigen::MatrixXd::Zero(5, n);
    for (int i = 0; i < 3; ++i) start_q(i, pose + i) = 1.0;
    for (int leg = 0; leg < 2; ++leg) {
      start_q(3 + leg, leg) = 1.0;
      end_q(3 + leg, 2 * intervals + leg) = 1.0;
    }
    end_q.topRows<3>() = end.jacobian;
    Eigen::Matrix<double, 5, 1> q0, qT;
    q0 << v.tail<3>(), v[0], v[1];
    qT << end.pose, v[2 * intervals], v[2 * intervals + 1];
    c.resize(m);
    jac.setZero(m, n);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto a = system.start.row(rows[i]).head<5>(), b = system.end.row(rows[i]).head<5>();
      c[i] = a.dot(q0) + b.dot(qT) - system.rhs[rows[i]];
      jac.row(i) = a * start_q + b * end_q;
    }
    for (std::size_t j = 0; j < held.size(); ++j) {  // θ_leg,k = bound
      const int unknown = 2 * held[j].node + held[j].face.leg, i = int(rows.size() + j);
      c[i] = v[unknown] - held[j].face.bound();
      jac(i, unknown) = 1.0;
    }
    hessian = energy + end.hessian;
  };
  // Newton on ∇E + Jᵀλ = 0, c = 0 (minimum-norm steps: a symmetry leaves the KKT matrix
  // singular).
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(m), c;
  Eigen::MatrixXd jac, hessian;
  DirectSecondOrder out;
  for (int iteration = 0; iteration < 20; ++iteration) {
    linearize(lambda, c, jac, hessian);
    if (iteration == 0)
      lambda = jac.transpose().completeOrthogonalDecomposition().solve(-energy * v);
    Eigen::VectorXd residual(n + m);
    residual << energy * v + jac.transpose() * lambda, c;
    out.kkt_residual = residual.lpNorm<Eigen::Infinity>();
    if (out.kkt_residual < 1e-10 && iteration > 0) break;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
    kkt.topLeftCorner(n, n) = hessian;
    kkt.topRightCorner(n, m) = jac.transpose();
    kkt.bottomLeftCorner(m, n) = jac;
    // Directions below 1e-9 of the largest pivot count as singular: a symmetry the grid only
    // approximates (the time shift of a stroke) would otherwise take a huge step.
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> decomposition;
    decomposition.setThreshold(1e-9);
    const Eigen::VectorXd step = decomposition.compute(kkt).solve(-residual);
    v += step.head(n);
    lambda += step.tail(m);
  }
  linearize(lambda, c, jac, hessian);
  out.held = int(held.size());
  out.held_multiplier = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < held.size(); ++j) {
    out.held_multiplier =
        std::min(out.held_multiplier, -held[j].face.inward() * lambda[rows.size() + j]);
  }
  // The symmetries {B^c R^τ} of docs/model.md §2 — the body-label shift (φ + c, θ − c) and
  // the rotation about the origin (φ + τ, (x0, y0) rotated) — are exact in the transcription
  // (its pose depends on θ + φ only, and rotates with the plane). A combination the boundary
  // equations keep (J g = 0) whose direction the reduced Hessian also maps to zero is a zero
  // mode of the problem, not of the extremal: quotiented. Nothing else is.
  Eigen::MatrixXd generators = Eigen::MatrixXd::Zero(n, 2);
  generators.col(0).head(pose).setConstant(-1.0);
  generators(n - 1, 0) = 1.0;
  generators(pose, 1) = -v[pose + 1];
  generators(pose + 1, 1) = v[pose];
  generators(n - 1, 1) = 1.0;
  const Eigen::MatrixXd tangent = NullSpace(jac);
  const Eigen::MatrixXd kept = generators * NullSpace(jac * generators);
  Eigen::MatrixXd constraints = jac;
  for (Eigen::Index g = 0; g < kept.cols(); ++g) {
    const Eigen::VectorXd direction = kept.col(g);
    const double moved = (tangent.transpose() * hessian * direction).norm();
    if (moved > 1e-8 * hessian.norm() * direction.norm()) continue;
    constraints.conservativeResize(constraints.rows() + 1, n);
    constraints.row(constraints.rows() - 1) = (metric * direction).transpose();
    ++out.quotiented;
  }
  const Eigen::MatrixXd z = NullSpace(constraints);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eigen(z.transpose() * hessian * z,
                                                                  z.transpose() * metric * z);
  // A stroke's time shift is a symmetry of the problem that the grid keeps only to its
  // truncation error: an eigenvalue ~1e-12 whose eigenvector is the nodes' time derivative.
  // Only such an eigenvalue is left out (and counted as quotiented).
  Eigen::VectorXd rate = Eigen::VectorXd::Zero(pose);
  for (int k = 0; k <= intervals; ++k) {
    const int before = k > 0 ? k - 1 : intervals - 1, after = k < intervals ? k + 1 : 1;
    rate.segment<2>(2 * k) = (v.segment<2>(2 * after) - v.segment<2>(2 * before)) / (2 * h);
  }
  std::vector<double> values;
  for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) {
    const Eigen::VectorXd mode = (z * eigen.eigenvectors().col(i)).head(pose);
    const double alignment = std::abs(mode.dot(rate)) / (mode.norm() * rate.norm() + 1e-300);
    if (std::abs(eigen.eigenvalues()[i]) < 1e-8 && alignment > 0.99) {
      ++out.quotiented;
      continue;
    }
    values.push_back(eigen.eigenvalues()[i]);
  }
  out.smallest = *std::min_element(values.begin(), values.end());

  out.nearest_zero = std::abs(values.front());
  for (double value : values) {
    out.nearest_zero = std::min(out.nearest_zero, std::abs(value));
    out.negative += value < 0.0;
  }
  return out;
}

// The verdict against the transcription's reduced Hessian at N = 200 and 400: a local minimum
// has none negative, a saddle at least one; the smallest eigenvalue converges (it changes by
// less than a tenth of itself from 200 to 400) and no zero mode is left unexplained.
void ExpectReducedHessianAgrees(const ShootingProblem& problem, const Extremal& extremal,
                                SecondOrderVerdict verdict, const std::string& what) {
  // With the box the grid resolves each junction to one interval: the smallest eigenvalue
  // converges like h, not h² (measured on the rotation: 0.355 at N = 200, 0.242 at 400).
  const double convergence = extremal.structure.unconstrained() ? 0.1 : 0.5;
  const DirectSecondOrder coarse = DirectReducedHessian(problem, extremal, 200);
  const DirectSecondOrder fine = DirectReducedHessian(problem, extremal, 400);
  std::cout << fmt::format(
                   "{}: reduced Hessian smallest {:.6g} (N 200) {:.6g} (N 400), {} negative, "
                   "nearest zero {:.3g}, KKT residual {:.2e}, quotiented {}, held {}\n",
                   what, coarse.smallest, fine.smallest, fine.negative, fine.nearest_zero,
                   fine.kkt_residual, fine.quotiented, fine.held)
            << fmt::format("   [coarse: residual {:.2e}, quotiented {}, negative {}]\n",
                           coarse.kkt_residual, coarse.quotiented, coarse.negative);
  EXPECT_LT(fine.kkt_residual, 1e-8) << what;
  EXPECT_NEAR(coarse.smallest, fine.smallest, convergence * std::abs(fine.smallest)) << what;
  if (fine.held > 0) {
    EXPECT_GT(fine.held_multiplier, 0.0) << what << ": not a KKT point of the box";
  }
  EXPECT_GT(fine.nearest_zero, 1e-3 * std::abs(fine.smallest)) << what << ": a zero mode";
  if (verdict == SecondOrderVerdict::kNotMin) {
    EXPECT_GE(fine.negative, 1) << what;
    EXPECT_LT(fine.smallest, 0.0) << what;
  } else {
    EXPECT_EQ(fine.negative, 0) << what;
    EXPECT_GT(fine.smallest, 0.0) << what;
  }
}

// Row (a)'s extremal and its first conjugate time (the Jacobi fields' scan up to 3T).
struct RowAConjugate {
  Extremal extremal;
  double t_c = 0.0;
};
RowAConjugate RowAWithConjugateTime() {
  RowAConjugate a{SolveReference("a")};
  ShootingProblem row_a{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  SecondOrderOptions scan_options;
  scan_options.scan_horizon = 3 * row_a.horizon;
  a.t_c = *AnalyzeSecondOrder(row_a, a.extremal, scan_options).first_conjugate_time;
  return a;
}

// A problem and its extremal.
struct SolvedProblem {
  ShootingProblem problem;
  Extremal extremal;
};

// The flow from z0 as the fixed-endpoint problem on [0, horizon] (40 segments), solved.
SolvedProblem SolveFixedEnds(const Vector10& z0, double horizon) {
  SolvedProblem f{
      ShootingProblem{BoundaryConditions::Parse(FixedEndpointText(z0, Flow(z0, horizon))), horizon,
                      40},
      {}};
  f.extremal = SolveExtremal(f.problem, NodesFromInitialState(f.problem, z0));
  return f;
}

// The extremals of tests/data/second_order/saddles.json (their q0, p0 are only guesses: each
// is solved again here), with their problems.
std::vector<SolvedProblem> SolveSaddles() {
  std::ifstream in(std::string(NAUPLIUS_TEST_DATA_DIR) + "/second_order/saddles.json");
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::vector<SolvedProblem> saddles;
  for (const auto& entry : doc["saddles"]) {
    ShootingProblem problem{BoundaryConditions::Parse(entry["bc"].get<std::string>())};
    Vector10 z0;
    z0 << testing::ToVector(entry["q0"]), testing::ToVector(entry["p0"]);
    Extremal extremal = SolveExtremal(problem, NodesFromInitialState(problem, z0));
    saddles.push_back({std::move(problem), std::move(extremal)});
  }
  return saddles;
}

TEST(SecondOrderTest, ConjugateTimeAgreesWithFiniteDifferenceJacobian) {
  // Row (a)'s extremal followed past T: its first conjugate time against the sign change of
  // det ∂q(t)/∂p(0) computed from the plain flow by finite differences.
  const Extremal a = SolveReference("a");
  ASSERT_TRUE(a.converged());
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  SecondOrderOptions options;
  options.scan_horizon = 3 * problem.horizon;
  const SecondOrder so = AnalyzeSecondOrder(problem, a, options);
  ASSERT_TRUE(so.first_conjugate_time.has_value());
  const double t_c = *so.first_conjugate_time;
  EXPECT_GT(t_c, problem.horizon);
  const double independent = BisectDeterminant(a.nodes.col(0), 0.97 * t_c, 1.03 * t_c);
  EXPECT_NEAR(t_c, independent, 1e-4 * independent);
}

// The scan's segments are integrated in parallel (FlowsOnHorizon): the verdict, the conjugate
// times and every sample must be those of the one-thread scan, to the last bit — on row (a)
// scanned to 3T (steps beyond T continue from z(T)) and on the rotation's multi-arc extremal.
void ExpectSameScanOnOneAndFourThreads(const ShootingProblem& problem, const Extremal& extremal,
                                       double scan_horizon) {
  SecondOrderOptions one, four;
  one.threads = 1;
  four.threads = 4;
  one.scan_horizon = four.scan_horizon = scan_horizon;
  const SecondOrder a = AnalyzeSecondOrder(problem, extremal, one);
  const SecondOrder b = AnalyzeSecondOrder(problem, extremal, four);
  ASSERT_TRUE(a.scan.integrated) << a.reason;
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.scan.times, b.scan.times);
  EXPECT_EQ(a.scan.sample_times, b.scan.sample_times);
  EXPECT_EQ(a.scan.f, b.scan.f);
  EXPECT_EQ(a.scan.sigma_min, b.scan.sigma_min);
  ASSERT_EQ(a.scan.segment_stms.size(), b.scan.segment_stms.size());
  for (std::size_t k = 0; k < a.scan.segment_stms.size(); ++k) {
    EXPECT_TRUE(a.scan.segment_stms[k] == b.scan.segment_stms[k]) << "segment " << k;
  }
}

TEST(SecondOrderTest, ScanDoesNotDependOnTheThreadCount) {
  const Extremal a = SolveReference("a");
  ASSERT_TRUE(a.converged());
  const ShootingProblem row_a{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  ExpectSameScanOnOneAndFourThreads(row_a, a, 3 * row_a.horizon);
}

TEST(SecondOrderTest, FixedEndpointVerdictChangesAtTheConjugateTime) {
  // The same extremal as a fixed-endpoint problem on [0, 0.9 t_c] (a local minimum) and on
  // [0, 1.1 t_c] (not one); the direct method classifies both independently.
  const RowAConjugate a = RowAWithConjugateTime();
  const Vector10 z0 = a.extremal.nodes.col(0);
  for (const double factor : {0.9, 1.1}) {
    const auto [fixed, extremal] = SolveFixedEnds(z0, factor * a.t_c);
    ASSERT_TRUE(extremal.converged()) << factor;
    EXPECT_NEAR(extremal.nodes.col(0)[5], z0[5], 1e-6 * std::max(1.0, std::abs(z0[5])));
    const SecondOrder so = AnalyzeSecondOrder(fixed, extremal);
    EXPECT_EQ(so.test, SecondOrderTest::kConjugate);
    const SecondOrderVerdict expected =
        factor < 1 ? SecondOrderVerdict::kLocalMin : SecondOrderVerdict::kNotMin;
    EXPECT_EQ(so.verdict, expected) << factor << ": " << so.reason;
    ExpectDescentAgrees(fixed, extremal, so.verdict, fmt::format("T = {} t_c", factor));
  }
}

// First and second central differences (ε = 1e-2) of the energy of the fixed-end problems
// through z0 + s·ε·a, zT + s·ε·b (s = −1, 0, 1), each solved by `solve` (false: not
// converged), against (M8.1)'s gradient 2(⟨p(T), b⟩ − ⟨p(0), a⟩) and `predicted` = Q(a, b).
void ExpectEnergyDifferencesMatch(
    const Vector10& z0, const Vector10& zT, const Vector10& ends, double predicted,
    const std::function<std::optional<double>(const ShootingProblem&)>& solve, int trial,
    double unheld = std::numeric_limits<double>::quiet_NaN()) {
  const double gradient = 2 * (zT.tail<5>().dot(ends.tail<5>()) - z0.tail<5>().dot(ends.head<5>()));
  const double eps = 1e-2;
  double energy[3];
  for (int s = -1; s <= 1; ++s) {
    Vector10 start = z0, end = zT;
    start.head<5>() += s * eps * ends.head<5>();
    end.head<5>() += s * eps * ends.tail<5>();
    const std::optional<double> e =
        solve(ShootingProblem{BoundaryConditions::Parse(FixedEndpointText(start, end))});
    ASSERT_TRUE(e.has_value()) << trial << " " << s;
    energy[s + 1] = *e;
  }
  const double second = (energy[2] - 2 * energy[1] + energy[0]) / (eps * eps);
  const double first = (energy[2] - energy[0]) / (2 * eps);
  std::cout << fmt::format(
      "trial {}: Q {:.8g} (without junction rows {:.6g}), second difference {:.8g}; gradient "
      "{:.8g}, first difference {:.8g}\n",
      trial, predicted, unheld, second, gradient, first);
  EXPECT_NEAR(second, predicted, 2e-3 * std::abs(predicted) + 1e-3) << trial;
  EXPECT_NEAR(first, gradient, 1e-3 * std::abs(gradient) + 1e-6) << trial;
  // Where junction rows apply, without them Q is another number: the rows are what the
  // energies measure.
  if (std::isfinite(unheld)) {
    EXPECT_GT(std::abs(unheld - second), 0.05 * std::abs(second)) << trial;
  }
}

TEST(SecondOrderTest, SecondVariationMatchesEnergiesOfPerturbedEndpoints) {
  // Q(a, b) of (M8.3) on the elastica against second differences of the energies of the
  // fixed-endpoint problems through q(0) + εa, q(T) + εb, each solved by shooting; and the
  // first differences against (M8.1).
  const Extremal elastica = SolveReference("elastica");
  ASSERT_TRUE(elastica.converged());
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  const SecondOrder so = AnalyzeSecondOrder(problem, elastica);
  ASSERT_EQ(so.scan.trivial, 0);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Vector10 z0 = elastica.nodes.col(0), zT = elastica.nodes.col(elastica.nodes.cols() - 1);
  for (int trial = 0; trial < 2; ++trial) {
    Vector10 ends;
    for (double& v : ends) v = normal(rng);
    ends.normalize();
    const double predicted =
        ends.dot(SecondVariationResponse(so.scan.segment_stms, so.scan.trivial_start, ends).col(0));
    ExpectEnergyDifferencesMatch(
        z0, zT, ends, predicted,
        [&](const ShootingProblem& fixed) -> std::optional<double> {
          const Extremal e = SolveExtremal(fixed, elastica.nodes);
          if (!e.converged()) return std::nullopt;
          return e.energy();
        },
        trial);
  }
}

TEST(SecondOrderTest, ReferenceExtremalsAreMinimaAndTheDirectMethodAgrees) {
  // docs/model.md §8: every reference extremal gets a verdict; all of them are local minima,
  // four of them also abnormal (corank 1), and descent from 1e-2 returns to them.
  for (const auto& reference : testing::LoadReferenceExtremals()) {
    ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
    const Extremal extremal = SolveReference(reference.name);
    ASSERT_TRUE(extremal.converged()) << reference.name;
    const SecondOrder so = AnalyzeSecondOrder(problem, extremal);
    EXPECT_EQ(so.verdict, SecondOrderVerdict::kLocalMin) << reference.name << ": " << so.reason;
    EXPECT_LT(so.asymmetry, 1e-8) << reference.name;
    EXPECT_LT(so.scan.trivial_drift, kTrivialFieldDrift) << reference.name;
    ExpectDescentAgrees(problem, extremal, so.verdict, reference.name);
  }
}

TEST(SecondOrderTest, SymmetryDirectionsAreQuotientedOnStrokeTargets) {
  // Periodic strokes with φ periodic keep the body-label shift and the time shift (composed
  // with a translation): two exact zero modes of Q on V, removed; what is left has a clear
  // sign. Three targets of the family (the 0.9 one once kept the time shift: its generator
  // met the boundary rows only to the nodes' 1e-9).
  for (const char* target : {"x(T)=0.1, y(T)=0.5", "x(T)=0.1, y(T)=0.9", "x(T)=-0.2, y(T)=0.3"}) {
    ShootingProblem problem{
        BoundaryConditions::Parse(std::string(target) + ", phi(T)=phi(0), stroke")};
    GlobalSearchOptions search;
    search.threads = 1;
    const GlobalSearchResult found = FindExtremals(problem, search);
    ASSERT_FALSE(found.extremals.empty()) << target;
    const SecondOrder so = AnalyzeSecondOrder(problem, found.extremals.front());
    EXPECT_EQ(so.variations, 3) << target;
    EXPECT_EQ(so.quotiented, 2) << target;
    ASSERT_TRUE(so.margin.has_value()) << target;
    EXPECT_GT(std::abs(*so.margin), 1e-4) << target << ": " << so.reason;
  }
}

TEST(SecondOrderTest, TrivialJacobiFieldsAreAbnormalCovectors) {
  // The corank-1 extremals: the trivial field's p-part at 0 annihilates F1 and F2 at q(0)
  // (docs/model.md (5.1)): an abnormal covector, found independently of the scan.
  const Extremal d = SolveReference("d");
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.8, y(T)=0.8, phi(T)=phi(0)")};
  const SecondOrder so = AnalyzeSecondOrder(problem, d);
  ASSERT_EQ(so.scan.trivial, 1);
  const Eigen::Matrix<double, 5, 2> fields =
      core::ControlFields(core::SwimmerModel{2}, d.nodes.col(0).head<5>());
  const Eigen::Matrix<double, 5, 1> lambda = so.scan.trivial_start.col(0);
  EXPECT_LT(std::abs(lambda.dot(fields.col(0))), 1e-8);
  EXPECT_LT(std::abs(lambda.dot(fields.col(1))), 1e-8);
}

TEST(SecondOrderTest, SaddleExtremalsOfTwoFamiliesAreNotMinima) {
  // Higher extremals the global search lists with a wide energy window (starting points in
  // tests/data/second_order/saddles.json are only guesses: each is solved again here), whose
  // verdict "not_min" the direct method confirms by descending below them.
  int saddles = 0;
  for (const auto& [problem, extremal] : SolveSaddles()) {
    const std::string bc = problem.bc.ToText();
    ASSERT_TRUE(extremal.converged()) << bc;
    const SecondOrder so = AnalyzeSecondOrder(problem, extremal);
    EXPECT_EQ(so.verdict, SecondOrderVerdict::kNotMin) << bc << ": " << so.reason;
    ExpectDescentAgrees(problem, extremal, SecondOrderVerdict::kNotMin, bc);
    saddles += so.verdict == SecondOrderVerdict::kNotMin;
  }
  EXPECT_GE(saddles, 2);
}

TEST(SecondOrderTest, ReducedHessianOfTheDirectTranscriptionAgreesWithTheVerdicts) {
  // Discretize-then-optimize against every verdict (docs/methods.md (M8.6)): the saddles of
  // tests/data/second_order/saddles.json, the lowest extremal of each of their families and
  // of a third, every reference extremal of docs/model.md §8 (strokes included), and the
  // fixed-endpoint problem before and after its conjugate time.
  int saddles = 0, minima = 0;
  for (const auto& [problem, extremal] : SolveSaddles()) {
    const std::string bc = problem.bc.ToText();
    ASSERT_TRUE(extremal.converged()) << bc;
    const SecondOrder so = AnalyzeSecondOrder(problem, extremal);
    ExpectReducedHessianAgrees(problem, extremal, so.verdict, bc);
    saddles += so.verdict == SecondOrderVerdict::kNotMin;
  }
  // The last: a stroke with φ free at both ends other than row (a)'s.
  for (const char* bc : {"phi(0)=0, phi(T)=pi", "x(T)=0.5, y(T)=0, phi(T)=phi(0)",
                         "x(T)=0.3, y(T)=0.2, phi(T)=0.5", "x(T)=-0.2, y(T)=0.3, stroke"}) {
    ShootingProblem problem{BoundaryConditions::Parse(bc)};
    GlobalSearchOptions search;
    search.threads = 1;
    const GlobalSearchResult found = FindExtremals(problem, search);
    ASSERT_FALSE(found.extremals.empty()) << bc;
    const SecondOrder so = AnalyzeSecondOrder(problem, found.extremals.front());
    ExpectReducedHessianAgrees(problem, found.extremals.front(), so.verdict, bc);
    minima += so.verdict == SecondOrderVerdict::kLocalMin;
  }
  for (const auto& reference : testing::LoadReferenceExtremals()) {
    ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
    const Extremal extremal = SolveReference(reference.name);
    const SecondOrder so = AnalyzeSecondOrder(problem, extremal);
    ExpectReducedHessianAgrees(problem, extremal, so.verdict, reference.name);
  }
  const RowAConjugate a = RowAWithConjugateTime();
  for (const double factor : {0.9, 1.1}) {
    const auto [fixed, extremal] = SolveFixedEnds(a.extremal.nodes.col(0), factor * a.t_c);
    ASSERT_TRUE(extremal.converged()) << factor;
    const SecondOrder so = AnalyzeSecondOrder(fixed, extremal);
    ExpectReducedHessianAgrees(fixed, extremal, so.verdict,
                               fmt::format("fixed ends, T = {} t_c", factor));
  }
  EXPECT_GE(saddles, 2);
  EXPECT_GE(minima, 4);
}

TEST(SecondOrderTest, ReducedHessianChangesSignAtTheConjugateTime) {
  // Row (a)'s extremal as a fixed-endpoint problem on [0, T]: the transcription's smallest
  // reduced-Hessian eigenvalue crosses zero where T passes the first conjugate time. Located
  // by bisection at N = 200 and 400 and extrapolated (the grid's error is O(h²)), against t_c
  // of the Jacobi fields.
  const RowAConjugate a = RowAWithConjugateTime();
  const double t_c = a.t_c;
  auto smallest = [&](double horizon, int intervals) {
    const SolvedProblem fixed = SolveFixedEnds(a.extremal.nodes.col(0), horizon);
    EXPECT_TRUE(fixed.extremal.converged()) << horizon;
    return DirectReducedHessian(fixed.problem, fixed.extremal, intervals).smallest;
  };
  double located[2];
  for (int i = 0; i < 2; ++i) {
    double lo = 0.95 * t_c, hi = 1.05 * t_c;
    ASSERT_GT(smallest(lo, 200 << i), 0.0);
    ASSERT_LT(smallest(hi, 200 << i), 0.0);
    for (int step = 0; step < 14; ++step) {
      const double mid = 0.5 * (lo + hi);
      (smallest(mid, 200 << i) > 0.0 ? lo : hi) = mid;
    }
    located[i] = 0.5 * (lo + hi);
  }
  const double extrapolated = (4 * located[1] - located[0]) / 3;
  std::cout << fmt::format(
      "t_c {:.10g}; reduced Hessian: {:.10g} (N 200), {:.10g} (N 400), "
      "extrapolated {:.10g}\n",
      t_c, located[0], located[1], extrapolated);
  EXPECT_NEAR(extrapolated, t_c, 1e-4 * t_c);
}

// A plane curve by RK4 in arc length: (x, y)' = (cos α, sin α), α' = κ(s, x, y).
template <typename Curvature>
std::vector<PathPoint> CurveByArcLength(Curvature curvature, double length, int steps) {
  const double h = length / steps;
  Eigen::Vector3d u(0.0, 0.0, 0.3);  // x, y, α
  auto rhs = [&](double s, const Eigen::Vector3d& v) {
    return Eigen::Vector3d(std::cos(v[2]), std::sin(v[2]), curvature(s, v[0], v[1]));
  };
  std::vector<PathPoint> path;
  for (int i = 0; i <= steps; ++i) {
    const double s = i * h;
    path.push_back({u[0], u[1], 1.0, curvature(s, u[0], u[1]), (i == 0 || i == steps) ? h / 2 : h});
    const Eigen::Vector3d k1 = rhs(s, u), k2 = rhs(s + h / 2, u + h / 2 * k1),
                          k3 = rhs(s + h / 2, u + h / 2 * k2), k4 = rhs(s + h, u + h * k3);
    u += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return path;
}

TEST(ElasticaFitTest, RecoversAnEulerElasticaAndRejectsAnotherCurve) {
  // κ = 2x − 3y + 0.5 exactly: the fit returns those coefficients with zero residual; a curve
  // with κ = 1 + sin 3s is no elastica.
  const EulerElasticaFit elastica = FitCurvature(
      CurveByArcLength([](double, double x, double y) { return 2 * x - 3 * y + 0.5; }, 2.0, 2000));
  ASSERT_TRUE(elastica.fitted);
  EXPECT_NEAR(elastica.a, 2.0, 1e-9);
  EXPECT_NEAR(elastica.b, -3.0, 1e-9);
  EXPECT_NEAR(elastica.c, 0.5, 1e-9);
  EXPECT_LT(elastica.relative_residual, 1e-10);
  EXPECT_TRUE(elastica.is_elastica());
  const EulerElasticaFit other = FitCurvature(
      CurveByArcLength([](double s, double, double) { return 1 + std::sin(3 * s); }, 6.0, 2000));
  ASSERT_TRUE(other.fitted);
  EXPECT_GT(other.relative_residual, 1e-2);
  EXPECT_FALSE(other.is_elastica());
}

TEST(ElasticaFitTest, APathOutOfRangeIsNotFittedAndSaysWhy) {
  // An elastica moved by 1e308 overflows the design matrix; a NaN position is no path.
  std::vector<PathPoint> far =
      CurveByArcLength([](double, double x, double y) { return 2 * x - 3 * y + 0.5; }, 2.0, 200);
  for (PathPoint& p : far) p.x += 1e308, p.y -= 1e308;
  const EulerElasticaFit overflow = FitCurvature(far);
  EXPECT_FALSE(overflow.fitted);
  EXPECT_NE(overflow.message.find("not finite"), std::string::npos) << overflow.message;
  far[3].x = std::nan("");
  const EulerElasticaFit nan = FitCurvature(far);
  EXPECT_FALSE(nan.fitted);
  EXPECT_EQ(nan.message, "the path is not finite");
}

TEST(ElasticaFitTest, ExtremalCurvatureMatchesFiniteDifferencesOfThePath) {
  // κ of ExtremalPath (exact velocity and acceleration) against central differences of the
  // positions of the flow, integrated a step ±h from one point (separate integrations from
  // t = 0 would carry the flow's amplification, 1e7 over a period, into the differences).
  const Extremal elastica = SolveReference("elastica");
  const Vector10 z0 = elastica.nodes.col(0);
  for (double t : {0.7, 2.1, 4.4}) {
    const double h = 1e-3;
    const Vector10 z = Flow(z0, t), zm = Flow(z, t - h, t), zp = Flow(z, t + h, t);
    const Eigen::Vector2d v = (zp.head<2>() - zm.head<2>()) / (2 * h);
    const Eigen::Vector2d acc = (zp.head<2>() - 2 * z.head<2>() + zm.head<2>()) / (h * h);
    const double kappa = (v[0] * acc[1] - v[1] * acc[0]) / std::pow(v.norm(), 3);
    const std::vector<PathPoint> path = ExtremalPath({t - h, t, t + h}, {zm, z, zp});
    EXPECT_NEAR(path[1].curvature, kappa, 1e-4 * std::max(1.0, std::abs(kappa))) << t;
  }
}

}  // namespace
}  // namespace nauplius::shooting

// Extremals with the box (docs/methods.md (M8.7)): the second variation on the critical cone
// against the energies of re-solved multi-arc problems, held ends against the same ends fixed
// by the boundary conditions, and the verdicts against the transcription with its active set.
namespace nauplius::shooting {
namespace {

struct BoxProblem {
  ShootingProblem problem;
  Extremal extremal;
};

BoxProblem SolveWithTheBox(const std::string& bc) {
  BoxProblem b{ShootingProblem{BoundaryConditions::Parse(bc)}, {}};
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  const GlobalSearchResult found = FindExtremals(b.problem, options);
  EXPECT_FALSE(found.extremals.empty()) << bc;
  if (!found.extremals.empty()) b.extremal = found.extremals.front();
  return b;
}

TEST(BoxSecondOrderTest, ScanDoesNotDependOnTheThreadCount) {
  const BoxProblem rotation = SolveWithTheBox("phi(0)=0, phi(T)=pi");
  ASSERT_TRUE(rotation.extremal.converged());
  ASSERT_FALSE(rotation.extremal.structure.unconstrained());
  ExpectSameScanOnOneAndFourThreads(rotation.problem, rotation.extremal, 0.0);
}

TEST(BoxSecondOrderTest, SecondVariationMatchesEnergiesOfReSolvedMultiArcProblems) {
  // The rotation with the box (six boundary arcs, both legs held at both ends): Q(a, b) of
  // (M8.3) with the junction rows of (M8.7) against second differences of the energies of the
  // fixed-end problems through q(0) + εa, q(T) + εb with the same arcs (their junction times
  // move), each solved by the multi-arc shooting; a, b random with δθ = 0 at the held ends.
  const BoxProblem rotation = SolveWithTheBox("phi(0)=0, phi(T)=pi");
  const Extremal& e = rotation.extremal;
  ASSERT_TRUE(e.converged());
  ASSERT_GE(e.structure.arc_count(), 3);
  const SecondOrder so = AnalyzeSecondOrder(rotation.problem, e);
  ASSERT_TRUE(so.scan.integrated);
  EXPECT_EQ(so.held_ends, 4);
  ArcStructure fixed_structure = e.structure;
  fixed_structure.end_faces.clear();  // the boundary conditions fix θ at both ends
  ExtremalOptions options;
  options.verification.require_box = true;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Vector10 z0 = e.nodes.col(0), zT = e.nodes.col(e.nodes.cols() - 1);
  for (int trial = 0; trial < 2; ++trial) {
    Vector10 ends = Vector10::Zero();
    for (int c : {0, 1, 2, 5, 6, 7}) ends[c] = normal(rng);
    ends.normalize();
    const double predicted =
        ends.dot(SecondVariationResponse(so.scan.segment_stms, so.scan.trivial_start, ends,
                                         HeldLegs::Of(e.structure))
                     .col(0));
    const double unheld =
        ends.dot(SecondVariationResponse(so.scan.segment_stms, so.scan.trivial_start, ends).col(0));
    ExpectEnergyDifferencesMatch(
        z0, zT, ends, predicted,
        [&](ShootingProblem fixed) -> std::optional<double> {
          fixed.horizon = rotation.problem.horizon;
          fixed.segments = int(e.nodes.cols()) - 1;
          const Extremal re = SolveExtremal(fixed, fixed_structure, e.nodes, options);
          if (!re.converged()) return std::nullopt;
          return re.energy();
        },
        trial, unheld);
  }
}

TEST(BoxSecondOrderTest, HeldEndsGiveTheVerdictOfTheSameEndsFixedByTheBoundaryConditions) {
  // An extremal inside the box whose free leg angles end on faces (positive multipliers):
  // the critical cone holds δθ = 0 there (M8.7). The same extremal of the problem that fixes
  // those angles in its boundary conditions (no box, the single-arc path of (M8.4)) must have
  // the same admissible variations and margin.
  const BoxProblem b = SolveWithTheBox("phi(0)=0, phi(T)=2.11");
  ASSERT_TRUE(b.extremal.converged());
  const SecondOrder boxed = AnalyzeSecondOrder(b.problem, b.extremal);
  ASSERT_GT(boxed.held_ends, 0);
  std::string text = "phi(0)=0, phi(T)=2.11";
  for (const EndFace& end : b.extremal.structure.end_faces) {
    text += fmt::format(", theta{}({})={:.17g}", end.face.leg + 1, end.at_end ? "T" : "0",
                        end.face.bound());
  }
  ShootingProblem pinned{BoundaryConditions::Parse(text)};
  pinned.segments = b.extremal.structure.total_segments();  // the nodes the search verified
  ExtremalOptions options;
  const Extremal same = VerifyNodes(pinned, b.extremal.nodes, options);
  ASSERT_TRUE(same.converged()) << text;
  const SecondOrder fixed = AnalyzeSecondOrder(pinned, same);
  EXPECT_EQ(boxed.verdict, fixed.verdict);
  EXPECT_EQ(boxed.variations, fixed.variations);
  ASSERT_TRUE(boxed.margin && fixed.margin);
  EXPECT_NEAR(*boxed.margin, *fixed.margin, 1e-8 * std::abs(*fixed.margin)) << boxed.reason;
}

TEST(BoxSecondOrderTest, VerdictsAgreeWithTheTranscriptionOnItsActiveSet) {
  // Box extremals of three families: the verdict against the inertia of the transcription's
  // reduced Hessian at N = 200 and 400 with the nodes on the extremal's boundary arcs and held
  // ends fixed on their faces (the active set), and against descent of the interior-point
  // transcription from the extremal perturbed by 1e-2 (it never leaves the box).
  int analyzed = 0;
  for (const char* bc :
       {"phi(0)=0, phi(T)=pi", "phi(0)=0, phi(T)=2.5", "x(T)=0.3, y(T)=0, phi(0)=0, phi(T)=2.6"}) {
    const BoxProblem b = SolveWithTheBox(bc);
    if (!b.extremal.converged()) continue;
    const SecondOrder so = AnalyzeSecondOrder(b.problem, b.extremal);
    EXPECT_NE(so.verdict, SecondOrderVerdict::kNotAnalyzed) << bc;
    EXPECT_GT(so.held_arcs + so.held_ends, 0) << bc;
    ExpectReducedHessianAgrees(b.problem, b.extremal, so.verdict, bc);
    ExpectDescentAgrees(b.problem, b.extremal, so.verdict, bc, /*box=*/true);
    ++analyzed;
  }
  EXPECT_EQ(analyzed, 3);
}

}  // namespace
}  // namespace nauplius::shooting
