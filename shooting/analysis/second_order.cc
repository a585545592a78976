#include "nauplius/shooting/analysis/second_order.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;
using Matrix10 = Eigen::Matrix<double, 10, 10>;
using Subspace = Eigen::Matrix<double, 10, 5>;  // columns (δq, δp) of Jacobi fields

// The Jacobi subspace at time t: orthonormal columns Y with Y_true = Y · C, sign(det C), and
// the number k of leading columns that are trivial fields (δq ≡ 0: an abnormal covector
// along a normal extremal, docs/methods.md §M8 "Extremals that are also abnormal").
struct SubspaceState {
  double t = 0.0;
  Vector10 z;
  Subspace y;
  int sign = 1;
  int trivial = 0;
};

// The 5×5 matrix whose singularity is a conjugate time: the q-block of the non-trivial
// fields next to the p-block of the trivial ones (their p-parts span the annihilator of
// every δq(t), so the two blocks together are singular iff the q-block loses rank).
Eigen::Matrix<double, 5, 5> ConjugateMatrix(const Subspace& y, int trivial) {
  Eigen::Matrix<double, 5, 5> m;
  m.leftCols(5 - trivial) = y.topRightCorner(5, 5 - trivial);
  m.rightCols(trivial) = y.bottomLeftCorner(5, trivial);
  return m;
}

// f of (M8.2) for an unnormalized basis y (the true one times C with sign(det C) = sign).
double ConjugateFunction(const Subspace& y, int sign, int trivial) {
  double norms = 1.0;
  for (int j = 0; j < 5; ++j) norms *= y.col(j).norm();
  return sign * ConjugateMatrix(y, trivial).determinant() / norms;
}

// Y ← Q of Y = QR, the sign of det R folded into state.sign. QR keeps the span of the
// leading (trivial) columns, so they stay first.
void Orthonormalize(const Subspace& y, SubspaceState& state) {
  Eigen::HouseholderQR<Subspace> qr(y);
  const Eigen::Matrix<double, 5, 5> r = qr.matrixQR().topRows<5>().triangularView<Eigen::Upper>();
  for (int j = 0; j < 5; ++j) {
    if (r(j, j) < 0.0) state.sign = -state.sign;
  }
  state.y = qr.householderQ() * Subspace::Identity();
}

double SigmaMin(const Subspace& orthonormal, int trivial) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 5, 5>> svd(ConjugateMatrix(orthonormal, trivial));
  return svd.singularValues().minCoeff();
}

hamiltonian::FlowOptions FlowOptionsOf(const SecondOrderOptions& options) {
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator.rtol = options.rtol;
  flow_options.integrator.atol = options.atol;
  flow_options.integrator.stop = options.stop;
  return flow_options;
}

// The linearized flows along the extremal: one integrator per leg set (interior arcs: every
// leg; boundary arcs: H without the resting leg, docs/box.md eq. B2).
class SubspaceFlow {
 public:
  explicit SubspaceFlow(const SecondOrderOptions& options) : options_(FlowOptionsOf(options)) {}

  // Φ(t0 → t1) and z(t1) from z(t0) under the Hamiltonian of `legs`; false on an integration
  // failure (message kept).
  bool Step(double t0, double t1, Vector10& z, Matrix10& stm,
            unsigned legs = hamiltonian::kAllLegs) {
    Eigen::VectorXd zz = z;
    Eigen::MatrixXd phi;
    const auto status = FlowOf(legs).Propagate(t0, t1, zz, &phi);
    if (!status.ok()) {
      message_ = fmt::format("the Jacobi fields could not be integrated at t = {:.6g}: {}",
                             status.t_reached, status.message);
      return false;
    }
    z = zz;
    stm = phi;
    return true;
  }
  // f at t from a state at s.t ≤ t (NaN on failure).
  double FunctionAt(const SubspaceState& s, double t, unsigned legs) {
    if (t == s.t) return ConjugateFunction(s.y, s.sign, s.trivial);
    Vector10 z = s.z;
    Matrix10 stm;
    if (!Step(s.t, t, z, stm, legs)) return std::numeric_limits<double>::quiet_NaN();
    return ConjugateFunction(stm * s.y, s.sign, s.trivial);
  }
  const std::string& message() const { return message_; }

 private:
  hamiltonian::NormalFlow& FlowOf(unsigned legs) {
    auto found = flows_.find(legs);
    if (found == flows_.end()) {
      hamiltonian::FlowOptions options = options_;
      options.active_legs = legs;
      found = flows_.emplace(legs, hamiltonian::NormalFlow(core::SwimmerModel{2}, options)).first;
    }
    return found->second;
  }

  hamiltonian::FlowOptions options_;
  std::map<unsigned, hamiltonian::NormalFlow> flows_;
  std::string message_;
};

// A basis of δp(0) with the candidate trivial directions first: the near-null space of
// ∂q(t)/∂p(0) over a short time (one unit, or T), where one matrix is well conditioned.
// The scan confirms that they stay trivial.
struct InitialBasis {
  Eigen::Matrix<double, 5, 5> directions = Eigen::Matrix<double, 5, 5>::Identity();
  int trivial = 0;
};

InitialBasis TrivialCandidates(const Nodes& nodes, double horizon, SubspaceFlow& flow) {
  InitialBasis basis;
  Vector10 z = nodes.col(0);
  Matrix10 stm;
  if (!flow.Step(0.0, std::min(horizon, 1.0), z, stm)) return basis;
  const Eigen::Matrix<double, 5, 5> x = stm.topRightCorner<5, 5>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 5, 5>> svd(x, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 5, 1> sigma = svd.singularValues();
  while (basis.trivial < 4 &&
         sigma(4 - basis.trivial) <= kTrivialFieldSigma * std::max(1.0, sigma(0))) {
    ++basis.trivial;
  }
  for (int j = 0; j < 5; ++j) basis.directions.col(j) = svd.matrixV().col(4 - j);  // smallest first
  return basis;
}

// The root of f in (s.t, t1] by bisection, f(s.t) and f(t1) of opposite signs.
double LocateRoot(SubspaceFlow& flow, const SubspaceState& s, double t1, unsigned legs) {
  double lo = s.t, hi = t1;
  const double f_lo = ConjugateFunction(s.y, s.sign, s.trivial);
  for (int i = 0; i < 60 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f_mid = flow.FunctionAt(s, mid, legs);
    if (!std::isfinite(f_mid)) break;
    if ((f_mid < 0.0) == (f_lo < 0.0)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Local minima of the sampled σ_min below kDoubleConjugateSigma, far below a level reached
// before them (a slow rise from t = 0 is not a dip), with no sign change of f next to them:
// where a conjugate point of even multiplicity may hide. `restarts`: samples from which the
// rise starts again (after a boundary arc's trivial fields are released at its exit, their δq
// grows from 0 as at t = 0), sorted.
std::vector<double> DoubleSuspects(const ConjugateScan& scan, const std::vector<int>& restarts) {
  std::vector<double> suspects;
  const auto& s = scan.sigma_min;
  double earlier_max = s.empty() ? 0.0 : s[0];
  std::size_t next_restart = 0;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    while (next_restart < restarts.size() && std::size_t(restarts[next_restart]) <= i) {
      earlier_max = 0.0;
      ++next_restart;
    }
    const bool dip = s[i] < kDoubleConjugateSigma && s[i] < 1e-2 * earlier_max &&
                     s[i] <= s[i - 1] && s[i] <= s[i + 1];
    const bool sign_change =
        (scan.f[i - 1] < 0.0) != (scan.f[i] < 0.0) || (scan.f[i] < 0.0) != (scan.f[i + 1] < 0.0);
    if (dip && !sign_change) suspects.push_back(scan.sample_times[i]);
    earlier_max = std::max(earlier_max, s[i]);
  }
  return suspects;
}

// The q-rows of the boundary equations (6.2) as (A_q, B_q) on (a, b) = (δq(0), δq(T)).
Eigen::MatrixXd BoundaryTangentRows(const BoundaryConditions& bc) {
  const BoundarySystem system = bc.System();
  Eigen::MatrixXd rows(0, 10);
  for (int r = 0; r < 10; ++r) {
    if (system.transversality[r]) continue;
    rows.conservativeResize(rows.rows() + 1, Eigen::NoChange);
    rows.block(rows.rows() - 1, 0, 1, 5) = system.start.block(r, 0, 1, 5);
    rows.block(rows.rows() - 1, 5, 1, 5) = system.end.block(r, 0, 1, 5);
  }
  return rows;
}

SecondOrderTest TestFor(const Eigen::MatrixXd& rows) {
  if (rows.rows() == 10) return SecondOrderTest::kConjugate;
  for (int r = 0; r < rows.rows(); ++r) {
    if (rows.row(r).head<5>().norm() > 0.0 && rows.row(r).tail<5>().norm() > 0.0) {
      return SecondOrderTest::kPeriodic;
    }
  }
  return SecondOrderTest::kFocal;
}

// An orthonormal basis of the null space of `m` (columns), singular values below
// `tolerance` × the largest counted as zero.
Eigen::MatrixXd NullSpace(const Eigen::MatrixXd& m, int dim, double tolerance = 1e-10) {
  if (m.rows() == 0) return Eigen::MatrixXd::Identity(dim, dim);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeFullV);
  const double scale = std::max(1.0, svd.singularValues().size() ? svd.singularValues()(0) : 0.0);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i) {
    rank += svd.singularValues()(i) > tolerance * scale;
  }
  return svd.matrixV().rightCols(dim - rank);
}

// An orthonormal basis of the span of the columns of m.
Eigen::MatrixXd Orthonormal(const Eigen::MatrixXd& m) {
  if (m.cols() == 0) return m;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU);
  const double scale = svd.singularValues()(0);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i)
    rank += svd.singularValues()(i) > 1e-10 * scale;
  return svd.matrixU().leftCols(rank);
}

// The symmetry generators of docs/model.md (2.6) as variations (a, b), with their names.
struct Generators {
  Eigen::MatrixXd columns = Eigen::MatrixXd(10, 0);
  std::vector<std::string> names;
  void Add(const Vector10& v, const char* name) {
    columns.conservativeResize(Eigen::NoChange, columns.cols() + 1);
    columns.col(columns.cols() - 1) = v;
    names.emplace_back(name);
  }
};

Generators SymmetryGenerators(const ArcStructure& structure, const Nodes& nodes) {
  // The time shift moves each end along the flow of its own arc's Hamiltonian.
  const hamiltonian::NormalHamiltonian h0(core::SwimmerModel{2}, structure.active_legs(0));
  const hamiltonian::NormalHamiltonian hT(core::SwimmerModel{2},
                                          structure.active_legs(structure.arc_count() - 1));
  const Vector10 z0 = nodes.col(0), zT = nodes.col(nodes.cols() - 1);
  Vector10 f0, fT;
  h0.VectorField(z0.data(), f0.data());
  hT.VectorField(zT.data(), fT.data());
  Generators g;
  Vector10 v;
  v << 0, 0, 1, -1, -1, 0, 0, 1, -1, -1;
  g.Add(v, "body_label");
  v << -z0[1], z0[0], 1, 0, 0, -zT[1], zT[0], 1, 0, 0;
  g.Add(v, "rotation");
  v << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0;
  g.Add(v, "translation_x");
  v << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0;
  g.Add(v, "translation_y");
  v << f0.head<5>(), fT.head<5>();
  g.Add(v, "time_shift");
  return g;
}

// The symmetry directions of V (in the coordinates `tangent` of V), orthonormal: the
// combinations of generators that satisfy every boundary row and that Q on V maps to zero.
// The kernel is taken on the span of the admissible combinations, not per combination: with
// the box some generators (the body-label shift moves the resting leg) are admissible ends but
// not zero modes, and a combination mixing them with a zero mode (the time shift) is neither.
Eigen::MatrixXd ZeroModes(const Eigen::MatrixXd& q_v, const Eigen::MatrixXd& rows,
                          const Eigen::MatrixXd& tangent, double scale, const Generators& g,
                          std::vector<std::string>& used) {
  // The time-shift generator satisfies the boundary rows only to the accuracy of the nodes
  // (~1e-9): combinations are taken to 1e-7, and the kernel test below decides.
  const Eigen::MatrixXd combos = NullSpace(Eigen::MatrixXd(rows * g.columns),
                                           static_cast<int>(g.columns.cols()), kGeneratorInV);
  const Eigen::MatrixXd candidates = Orthonormal(g.columns * combos);
  Eigen::MatrixXd in_v(tangent.cols(), 0);
  for (int c = 0; c < candidates.cols(); ++c) {
    const Eigen::VectorXd coordinates = tangent.transpose() * candidates.col(c);
    if ((tangent * coordinates - candidates.col(c)).norm() > kGeneratorInV) continue;  // not in V
    in_v.conservativeResize(Eigen::NoChange, in_v.cols() + 1);
    in_v.col(in_v.cols() - 1) = coordinates.normalized();
  }
  if (in_v.cols() == 0) return in_v;
  const Eigen::MatrixXd span = Orthonormal(in_v);
  const Eigen::MatrixXd kernel = NullSpace(Eigen::MatrixXd(q_v * span / scale),
                                           static_cast<int>(span.cols()), kZeroModeTolerance);
  const Eigen::MatrixXd modes = span * kernel;
  if (modes.cols() == 0) return modes;
  // The generators taking part in the modes.
  const Eigen::MatrixXd weights =
      g.columns.completeOrthogonalDecomposition().solve(Eigen::MatrixXd(tangent * modes));
  for (int j = 0; j < weights.rows(); ++j) {
    if (weights.row(j).norm() > 1e-8) used.push_back(g.names[j]);
  }
  return modes;
}

Eigen::VectorXd SymmetricEigenvalues(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (m + m.transpose())).eigenvalues();
}

// Rows e_θ on (a, b) = (δq(0), δq(T)): δθ_leg = 0 at the start (at_end false) or at T.
Eigen::RowVectorXd HeldEndRow(int leg, bool at_end) {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(10);
  row[(at_end ? 5 : 0) + 3 + leg] = 1.0;
  return row;
}

void AppendRow(Eigen::MatrixXd& rows, const Eigen::RowVectorXd& row) {
  rows.conservativeResize(rows.rows() + 1, 10);
  rows.row(rows.rows() - 1) = row;
}

// (M8.7): what the box adds to V. A boundary arc at an end holds δθ_i = 0 there (the Jacobi
// fields cannot join other ends: `joinable`); an end face with a positive multiplier holds it
// too (`cone`). A multiplier at zero leaves the half-space s·δθ_i ≥ 0, on which a quadratic
// form has the sign it has on the whole space (Q(−v) = Q(v)): no row.
struct HeldEndRows {
  Eigen::MatrixXd joinable = Eigen::MatrixXd(0, 10), cone = Eigen::MatrixXd(0, 10);
  int count = 0;
};

HeldEndRows HeldEnds(const ArcStructure& structure, const Verification& verification,
                     double scale) {
  HeldEndRows held;
  if (structure.arcs.front().kind == ArcKind::kBoundary) {
    AppendRow(held.joinable, HeldEndRow(structure.arcs.front().face.leg, false));
  }
  if (structure.arcs.back().kind == ArcKind::kBoundary) {
    AppendRow(held.joinable, HeldEndRow(structure.arcs.back().face.leg, true));
  }
  const auto on_arc = [&](const EndpointMultiplier& m) {
    const Arc& arc = m.at_end ? structure.arcs.back() : structure.arcs.front();
    return arc.kind == ArcKind::kBoundary && arc.face.leg == m.face.leg;
  };
  for (const EndpointMultiplier& m : verification.endpoint_multipliers) {
    if (!on_arc(m) && m.value > kMultiplierSignTolerance * scale) {  // (arcs: held above)
      AppendRow(held.cone, HeldEndRow(m.face.leg, m.at_end));
    }
  }
  held.count = static_cast<int>(held.joinable.rows() + held.cone.rows());
  return held;
}

Eigen::MatrixXd Stacked(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd out(a.rows() + b.rows(), 10);
  if (a.rows() > 0) out.topRows(a.rows()) = a;  // (blocks of empty matrices: UB)
  if (b.rows() > 0) out.bottomRows(b.rows()) = b;
  return out;
}

// What Q of (M8.3) is evaluated with: the segment matrices, the trivial fields' gauge and
// the box's junction rows.
struct JacobiSystem {
  const std::vector<Matrix10>& segment_stms;
  const Eigen::MatrixXd& trivial_start;
  HeldLegs held;
  Eigen::MatrixXd Response(const Eigen::MatrixXd& ends) const {
    return SecondVariationResponse(segment_stms, trivial_start, ends, held);
  }
};

// (M8.4), (M8.5), (M8.7): Q on the admissible variations V (within the ends Jacobi fields can
// join, all of R¹⁰ unless trivial fields exist or a boundary arc holds an end), symmetry
// directions removed.
void MarginOnTangentSpace(const ArcStructure& structure, const Nodes& nodes,
                          const Eigen::MatrixXd& rows, const HeldEndRows& held_ends,
                          SecondOrder& result) {
  const ConjugateScan& scan = result.scan;
  Eigen::MatrixXd joinable_rows(scan.trivial, 10);  // ⟨λ(T), b⟩ − ⟨λ(0), a⟩ = 0
  if (scan.trivial > 0) {
    joinable_rows << -scan.trivial_start.transpose(), scan.trivial_end.transpose();
  }
  joinable_rows = Stacked(joinable_rows, held_ends.joinable);
  const Eigen::MatrixXd all_rows = Stacked(Stacked(rows, joinable_rows), held_ends.cone);
  const JacobiSystem system{scan.segment_stms, scan.trivial_start, HeldLegs::Of(structure)};
  const Eigen::MatrixXd joinable = NullSpace(joinable_rows, 10);
  const Eigen::MatrixXd q_joinable = joinable.transpose() * system.Response(joinable);
  if (!q_joinable.allFinite()) return;
  result.form_computed = true;
  result.asymmetry =
      (q_joinable - q_joinable.transpose()).norm() / std::max(q_joinable.norm(), 1e-300);
  const double scale = std::max(SymmetricEigenvalues(q_joinable).cwiseAbs().maxCoeff(), 1e-300);
  const Eigen::MatrixXd tangent = NullSpace(all_rows, 10);
  result.variations = static_cast<int>(tangent.cols());
  result.basis = tangent;
  if (tangent.cols() == 0) return;
  result.form = tangent.transpose() * system.Response(tangent);
  const Eigen::MatrixXd modes = ZeroModes(result.form, all_rows, tangent, scale,
                                          SymmetryGenerators(structure, nodes), result.symmetries);
  result.quotiented = static_cast<int>(modes.cols());
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(tangent.cols(), tangent.cols());
  const Eigen::MatrixXd kept =
      modes.cols() == 0 ? identity : Orthonormal(identity - modes * modes.transpose());
  if (kept.cols() == 0) return;
  result.margin = SymmetricEigenvalues(kept.transpose() * result.form * kept)(0) / scale;
}

// A conjugate time on (0, T] or a double suspect there decides alone.
bool ConjugateVerdict(double horizon, SecondOrder& result) {
  const ConjugateScan& scan = result.scan;
  const double end_tolerance = 1e-8 * horizon;
  for (double t : scan.times) {
    if (t > horizon + end_tolerance) break;
    const bool at_end = t >= horizon - end_tolerance;
    result.verdict = at_end ? SecondOrderVerdict::kDegenerate : SecondOrderVerdict::kNotMin;
    result.reason = fmt::format("conjugate time {:.10g} {}", t, at_end ? "at T" : "inside (0, T)");
    return true;
  }
  for (double t : scan.double_suspects) {
    if (t > horizon + end_tolerance) break;
    result.verdict = SecondOrderVerdict::kDegenerate;
    result.reason = fmt::format("the Jacobi fields nearly vanish at t = {:.6g} (σ_min < {:g})", t,
                                kDoubleConjugateSigma);
    return true;
  }
  return false;
}

void DecideVerdict(double horizon, SecondOrder& result) {
  if (!ConjugateVerdict(horizon, result)) {
    if (result.variations > 0 && !result.form_computed) {
      result.verdict = SecondOrderVerdict::kDegenerate;
      result.reason = "the reduced second variation is singular (a conjugate time at T)";
    } else if (!result.margin) {
      result.verdict = SecondOrderVerdict::kLocalMin;
      result.reason = result.variations == 0 ? "no conjugate time in (0, T]"
                                             : "no conjugate time in (0, T]; every admissible "
                                               "endpoint variation is a symmetry";
    } else {
      const double margin = *result.margin;
      const double tolerance = std::max(kMarginTolerance, kMarginErrorFactor * result.asymmetry);
      result.margin_tolerance = tolerance;
      result.verdict = margin > tolerance    ? SecondOrderVerdict::kLocalMin
                       : margin < -tolerance ? SecondOrderVerdict::kNotMin
                                             : SecondOrderVerdict::kDegenerate;
      result.reason = fmt::format(
          "no conjugate time in (0, T]; smallest eigenvalue of the second "
          "variation on the admissible endpoint variations {:.3e} "
          "(relative)",
          margin);
    }
  }
  // Also abnormal: the normal second variation is a sufficient test only; a negative one
  // does not decide (another multiplier may make the Hessian of the Lagrangian positive).
  if (result.scan.trivial > 0 && result.verdict == SecondOrderVerdict::kNotMin) {
    result.verdict = SecondOrderVerdict::kDegenerate;
    result.reason += fmt::format(
        "; the extremal is also abnormal (corank {}), where this "
        "does not decide",
        result.scan.trivial);
  }
}

// One sub-step of the scan: its span, the Hamiltonian's legs, the shooting segment it belongs
// to (−1 beyond T), and the arc a > 0 that begins with it (−1: none).
struct ScanStep {
  double t0 = 0.0, t1 = 0.0;
  unsigned legs = hamiltonian::kAllLegs;
  int segment = -1;
  bool starts_segment = false, ends_segment = false;
  int enters_arc = -1;
};

// Every shooting segment of [0, T] in `per_segment` equal sub-steps, then (one interior arc
// only: beyond T the box would change the structure) sub-steps of the last length to scan_end.
std::vector<ScanStep> PlanScan(const ArcStructure& structure, double horizon, double scan_end,
                               int per_segment) {
  std::vector<ScanStep> plan;
  const std::vector<double> nodes = structure.NodeTimes(horizon);
  for (int k = 0; k + 1 < static_cast<int>(nodes.size()); ++k) {
    const int arc = structure.arc_of_segment(k);
    const double step = (nodes[k + 1] - nodes[k]) / per_segment;
    for (int j = 0; j < per_segment; ++j) {
      ScanStep s;
      s.t0 = nodes[k] + j * step;
      s.t1 = j + 1 == per_segment ? nodes[k + 1] : nodes[k] + (j + 1) * step;
      s.legs = structure.active_legs(arc);
      s.segment = k;
      s.starts_segment = j == 0;
      s.ends_segment = j + 1 == per_segment;
      s.enters_arc = (j == 0 && arc > 0 && structure.first_segment(arc) == k) ? arc : -1;
      plan.push_back(s);
    }
  }
  if (!structure.unconstrained() || plan.empty()) return plan;
  const double step = plan.back().t1 - plan.back().t0;
  for (double t = horizon; t < scan_end - 1e-9 * step;) {
    ScanStep s;
    s.t0 = t;
    s.t1 = std::min(scan_end, t + step);
    plan.push_back(s);
    t = s.t1;
  }
  return plan;
}

// The flow over each step of the plan on [0, T]: z and Φ at its end. Every shooting segment
// starts again from its own node, so the segments are independent of each other and of the
// fields: they are integrated once, in parallel (each on its own integrators; the values do
// not depend on the scheduling), and shared by both passes of ScanConjugateTimes. Steps
// beyond T (segment −1) continue from z(T) and are left to the scan. A failed step ends its
// segment: `message` says where.
struct StepFlow {
  bool integrated = false;
  std::string message;
  Vector10 z;
  Matrix10 stm;
};

std::vector<StepFlow> FlowsOnHorizon(const std::vector<ScanStep>& plan, const Nodes& nodes,
                                     const SecondOrderOptions& options) {
  std::vector<int> segment_starts;
  for (int s = 0; s < static_cast<int>(plan.size()); ++s) {
    if (plan[s].segment >= 0 && plan[s].starts_segment) segment_starts.push_back(s);
  }
  std::vector<StepFlow> flows(plan.size());
  const int segments = static_cast<int>(segment_starts.size());
  core::ParallelForChunks(segments, options.threads, [&](int, int begin, int end) {
    SubspaceFlow flow(options);  // one set of integrators per chunk of segments
    for (int k = begin; k < end; ++k) {
      Vector10 z = nodes.col(plan[segment_starts[k]].segment);
      for (int s = segment_starts[k]; s < static_cast<int>(plan.size()) && plan[s].segment >= 0;
           ++s) {
        if (s > segment_starts[k] && plan[s].starts_segment) break;
        StepFlow& step = flows[s];
        step.integrated = flow.Step(plan[s].t0, plan[s].t1, z, step.stm, plan[s].legs);
        if (!step.integrated) {
          step.message = flow.message();
          break;
        }
        step.z = z;
      }
    }
  });
  return flows;
}

// A junction at the start of arc a (M8.7): the leg of a boundary arc that ends is released
// (the column (0, e_pθ) is an ordinary field from now on); the leg of a boundary arc that
// begins is held: the fields keep δθ_i = 0 and gain the free jump (0, e_pθi), a trivial field
// on the arc (p_θi does not enter the flow of B2). Lagrangian before, Lagrangian after.
void EnterArc(const ArcStructure& structure, int a, SubspaceState& state) {
  if (structure.arcs[a - 1].kind == ArcKind::kBoundary) state.trivial = 0;
  if (structure.arcs[a].kind != ArcKind::kBoundary) return;
  const int row = 3 + structure.arcs[a].face.leg;
  const Eigen::Matrix<double, 1, 5> theta_row = state.y.row(row);
  const Eigen::JacobiSVD<Eigen::Matrix<double, 1, 5>> svd(theta_row, Eigen::ComputeFullV);
  Subspace y;
  y.col(0) = Vector10::Unit(5 + row);
  y.rightCols<4>() = state.y * svd.matrixV().rightCols<4>();
  Orthonormalize(y, state);
  state.trivial = 1;
}

// After a junction the basis changed: its orientation is chosen so that f keeps the sign it
// had before (no conjugate time sits on the junction), as soon as σ_min is resolved again.
// Returns the sign still to be matched (0: none).
int MatchOrientation(SubspaceState& state, int pending) {
  if (pending == 0 || SigmaMin(state.y, state.trivial) < kResolvedSigma) return pending;
  const double f = ConjugateFunction(state.y, state.sign, state.trivial);
  if ((f < 0.0) != (pending < 0)) state.sign = -state.sign;
  return 0;
}

void RecordSample(const SubspaceState& state, double horizon, bool global_trivial,
                  ConjugateScan& scan) {
  scan.sample_times.push_back(state.t);
  scan.f.push_back(ConjugateFunction(state.y, state.sign, state.trivial));
  scan.sigma_min.push_back(SigmaMin(state.y, state.trivial));
  if (global_trivial) {
    scan.trivial_drift =
        std::max(scan.trivial_drift, state.y.topLeftCorner(5, state.trivial).norm());
  }
  if (std::abs(state.t - horizon) <= 1e-12 * horizon) scan.sigma_min_at_end = scan.sigma_min.back();
}

// The initial fields δq(0) = 0, δp(0) = the basis directions. When the extremal starts on a
// boundary arc of leg i only leg j moves, along F_j: every δp(0) with ⟨δp(0), F_j(q(0))⟩ = 0
// (four directions, (0, e_pθi) among them) gives δq ≡ 0 on that arc (⟨λ, F_j⟩ is conserved
// along the linearized flow of one field), so those four come first as trivial fields, and
// the fifth is F_j itself.
SubspaceState InitialState(const ArcStructure& structure, const Nodes& nodes,
                           const InitialBasis& basis) {
  SubspaceState state;
  state.trivial = basis.trivial;
  state.z = nodes.col(0);
  state.y << Eigen::Matrix<double, 5, 5>::Zero(), basis.directions;
  if (structure.arcs.front().kind == ArcKind::kBoundary) {
    const int moving = 1 - structure.arcs.front().face.leg;
    const Eigen::Matrix<double, 5, 1> field =
        core::ControlFields(core::SwimmerModel{2}, nodes.col(0).head<5>()).col(moving);
    const Eigen::JacobiSVD<Eigen::Matrix<double, 1, 5>> svd(field.transpose(), Eigen::ComputeFullV);
    state.y.setZero();
    state.y.bottomLeftCorner<5, 4>() = svd.matrixV().rightCols<4>();
    state.y.bottomRightCorner<5, 1>() = field.normalized();
    state.trivial = 4;
  }
  return state;
}

// z and Φ at the end of step `at`: on [0, T] the precomputed flow, beyond T continued from
// z(T) in `state`. False with `message` on an integration failure.
bool FlowOverStep(const ScanStep& at, const StepFlow& precomputed, const SubspaceState& state,
                  SubspaceFlow& flow, Vector10& z, Matrix10& stm, std::string& message) {
  if (at.segment >= 0) {
    if (!precomputed.integrated) message = precomputed.message;
    z = precomputed.z;
    stm = precomputed.stm;
    return precomputed.integrated;
  }
  z = state.z;
  if (flow.Step(state.t, at.t1, z, stm, at.legs)) return true;
  message = flow.message();
  return false;
}

// The scan along `plan`, its steps on [0, T] taken from `flows` (FlowsOnHorizon).
ConjugateScan ScanFrom(const ShootingProblem& problem, const ArcStructure& structure,
                       const Nodes& nodes, const std::vector<ScanStep>& plan,
                       const std::vector<StepFlow>& flows, const InitialBasis& basis,
                       SubspaceFlow& flow) {
  ConjugateScan scan;
  scan.trivial = basis.trivial;
  SubspaceState state = InitialState(structure, nodes, basis);
  Eigen::Matrix<double, 10, Eigen::Dynamic> trivial_fields = state.y.leftCols(basis.trivial);
  scan.trivial_start = basis.directions.leftCols(basis.trivial);
  Matrix10 segment_stm = Matrix10::Identity();
  int pending = 0;
  std::vector<int> restarts;  // samples after a boundary arc released its trivial fields
  for (std::size_t index = 0; index < plan.size(); ++index) {
    const ScanStep& at = plan[index];
    if (at.enters_arc > 0) {
      const bool resolved = !scan.sigma_min.empty() && scan.sigma_min.back() >= kResolvedSigma;
      pending = resolved ? (scan.f.back() < 0.0 ? -1 : 1) : 0;
      if (structure.arcs[at.enters_arc - 1].kind == ArcKind::kBoundary) {
        restarts.push_back(static_cast<int>(scan.sigma_min.size()));
      }
      EnterArc(structure, at.enters_arc, state);
      pending = MatchOrientation(state, pending);
    }
    // On [0, T] every shooting segment starts again from its own node (the verified values;
    // the root location below integrates from it too); beyond T the flow continues from z(T).
    if (at.starts_segment) state.z = nodes.col(at.segment);
    Vector10 z;
    Matrix10 stm;
    if (!FlowOverStep(at, flows[index], state, flow, z, stm, scan.message)) return scan;
    const Subspace y1 = stm * state.y;
    const double f0 = ConjugateFunction(state.y, state.sign, state.trivial);
    const double f1 = ConjugateFunction(y1, state.sign, state.trivial);
    // Near t = 0 the q-block vanishes to high order (σ_min ~ t⁵ for growth (2,3,5)): its sign is
    // rounding until σ_min is resolved; no conjugate time lies there (short arcs minimize).
    const bool resolved =
        pending == 0 && !scan.sigma_min.empty() && scan.sigma_min.back() >= kResolvedSigma;
    if (resolved && (f0 < 0.0) != (f1 < 0.0)) {
      scan.times.push_back(LocateRoot(flow, state, at.t1, at.legs));
    }
    if (at.segment >= 0) {
      segment_stm = stm * segment_stm;
      if (basis.trivial > 0) trivial_fields = stm * trivial_fields;
      if (at.ends_segment) {
        scan.segment_stms.push_back(segment_stm);
        segment_stm.setIdentity();
      }
    }
    Orthonormalize(y1, state);
    state.t = at.t1;
    state.z = z;
    pending = MatchOrientation(state, pending);
    RecordSample(state, problem.horizon, basis.trivial > 0, scan);
  }
  // Blocks of an empty matrix offset a null pointer (undefined behaviour, clang's UBSan).
  if (basis.trivial > 0) scan.trivial_end = trivial_fields.bottomRows<5>();
  scan.double_suspects = DoubleSuspects(scan, restarts);
  scan.integrated = true;
  return scan;
}

}  // namespace

const char* SecondOrderTestName(SecondOrderTest test) {
  switch (test) {
    case SecondOrderTest::kConjugate:
      return "conjugate";
    case SecondOrderTest::kFocal:
      return "focal";
    case SecondOrderTest::kPeriodic:
      return "periodic";
  }
  return "conjugate";
}

const char* SecondOrderVerdictName(SecondOrderVerdict verdict) {
  switch (verdict) {
    case SecondOrderVerdict::kLocalMin:
      return "local_min";
    case SecondOrderVerdict::kNotMin:
      return "not_min";
    case SecondOrderVerdict::kDegenerate:
      return "degenerate";
    case SecondOrderVerdict::kNotAnalyzed:
      return "not_analyzed";
  }
  return "not_analyzed";
}

ConjugateScan ScanConjugateTimes(const ShootingProblem& problem, const Nodes& nodes,
                                 const SecondOrderOptions& options) {
  return ScanConjugateTimes(
      problem, ArcStructure::SingleInterior(static_cast<int>(nodes.cols()) - 1), nodes, options);
}

ConjugateScan ScanConjugateTimes(const ShootingProblem& problem, const ArcStructure& structure,
                                 const Nodes& nodes, const SecondOrderOptions& options) {
  SubspaceFlow flow(options);
  // Trivial fields along the whole extremal are looked for on one interior arc only (on a
  // multi-arc extremal a field with δq ≡ 0 would have to annihilate both legs' fields on the
  // interior arcs; the block system of (M8.3) is singular if one exists, and says so).
  const InitialBasis basis =
      structure.unconstrained() ? TrivialCandidates(nodes, problem.horizon, flow) : InitialBasis{};
  const double scan_end = std::max(problem.horizon, options.scan_horizon);
  const std::vector<ScanStep> plan =
      PlanScan(structure, problem.horizon, scan_end, std::max(1, options.substeps_per_segment));
  const std::vector<StepFlow> flows = FlowsOnHorizon(plan, nodes, options);
  ConjugateScan scan = ScanFrom(problem, structure, nodes, plan, flows, basis, flow);
  if (scan.integrated && scan.trivial > 0 && scan.trivial_drift > kTrivialFieldDrift) {
    // The candidates did not stay trivial: an ordinary extremal with a small singular value.
    InitialBasis plain = basis;
    plain.trivial = 0;
    scan = ScanFrom(problem, structure, nodes, plan, flows, plain, flow);
  }
  return scan;
}

HeldLegs HeldLegs::Of(const ArcStructure& structure) {
  HeldLegs held;
  for (int a = 1; a < structure.arc_count(); ++a) {
    if (structure.arcs[a].kind == ArcKind::kBoundary) {
      held.entries.emplace_back(structure.first_segment(a), structure.arcs[a].face.leg);
    }
  }
  if (structure.arcs.back().kind == ArcKind::kBoundary) {
    held.final_leg = structure.arcs.back().face.leg;
  }
  return held;
}

namespace {

// The rows of the Jacobi boundary-value problem's block system (M8.3, M8.7), in order:
// continuity per segment, δθ_i = 0 at each held entry, the ends, the trivial fields' gauge.
std::vector<Eigen::Triplet<double>> JacobiBlockEntries(const std::vector<Matrix10>& segment_stms,
                                                       const Eigen::MatrixXd& trivial_start,
                                                       const HeldLegs& held) {
  const int segments = static_cast<int>(segment_stms.size());
  const int fields = 10 * (segments + 1), held_count = static_cast<int>(held.entries.size());
  const int trivial = static_cast<int>(trivial_start.cols());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(segments) * 110 + 20 * held_count + 10 + 5 * trivial);
  for (int k = 0; k < segments; ++k) {  // J(t_{k+1}) − Φ_k (J(t_k) + ν e_pθ) = 0
    for (int i = 0; i < 10; ++i) {
      entries.emplace_back(10 * k + i, 10 * (k + 1) + i, 1.0);
      for (int j = 0; j < 10; ++j)
        entries.emplace_back(10 * k + i, 10 * k + j, -segment_stms[k](i, j));
    }
  }
  for (int e = 0; e < held_count; ++e) {  // the free jump ν_e of δp_θ, and δθ = 0 at entry
    const auto [node, leg] = held.entries[e];
    for (int i = 0; i < 10; ++i)
      entries.emplace_back(10 * node + i, fields + e, -segment_stms[node](i, 8 + leg));
    entries.emplace_back(10 * segments + e, 10 * node + 3 + leg, 1.0);
  }
  const int ends_row = 10 * segments + held_count;
  for (int i = 0; i < 5; ++i) {
    entries.emplace_back(ends_row + i, i, 1.0);  // δq(0) = a
    // δq(T) = b; a boundary arc at T already holds δθ = 0 there, and the jump entering it
    // moves nothing but δp_θ on it: that row becomes the gauge ν = 0 (δp_θ(0) = 0 when the
    // arc is the whole horizon).
    if (held.final_leg >= 0 && i == 3 + held.final_leg) {
      const int gauge = held_count > 0 ? fields + held_count - 1 : 8 + held.final_leg;
      entries.emplace_back(ends_row + 5 + i, gauge, 1.0);
    } else {
      entries.emplace_back(ends_row + 5 + i, 10 * segments + i, 1.0);
    }
  }
  for (int j = 0; j < trivial; ++j) {  // gauge: no trivial field in δp(0)
    for (int i = 0; i < 5; ++i) entries.emplace_back(ends_row + 10 + j, 5 + i, trivial_start(i, j));
  }
  return entries;
}

}  // namespace

Eigen::MatrixXd SecondVariationResponse(const std::vector<Matrix10>& segment_stms,
                                        const Eigen::MatrixXd& trivial_start,
                                        const Eigen::MatrixXd& ends, const HeldLegs& held) {
  const int segments = static_cast<int>(segment_stms.size());
  const int held_count = static_cast<int>(held.entries.size());
  const int unknowns = 10 * (segments + 1) + held_count;
  const int trivial = static_cast<int>(trivial_start.cols());
  const auto entries = JacobiBlockEntries(segment_stms, trivial_start, held);
  Eigen::SparseMatrix<double> block_system(unknowns + trivial, unknowns);
  block_system.setFromTriplets(entries.begin(), entries.end());
  block_system.makeCompressed();
  Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr(block_system);
  Eigen::MatrixXd response =
      Eigen::MatrixXd::Constant(10, ends.cols(), std::numeric_limits<double>::quiet_NaN());
  if (qr.info() != Eigen::Success || qr.rank() < unknowns) return response;
  const int ends_row = 10 * segments + held_count;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns + trivial, ends.cols());
  rhs.middleRows(ends_row, 10) = ends;
  if (held.final_leg >= 0) rhs.row(ends_row + 8 + held.final_leg).setZero();  // the gauge row
  const Eigen::MatrixXd fields = qr.solve(rhs);
  // Column j: the Jacobi field with (a, b) = ends_j; Q (a, b) = 2 (−δp(0), δp(T)) by (M8.1),
  // (M8.3); the jumps add ν·δθ = 0 at the held entries (M8.7).
  response.topRows<5>() = -2.0 * fields.middleRows(5, 5);
  response.bottomRows<5>() = 2.0 * fields.middleRows(10 * segments + 5, 5);
  return response;
}

}  // namespace nauplius::shooting

namespace nauplius::shooting {

namespace {

// (M8.7) holds for a strictly active constraint: η > 0 on every boundary arc. Where η
// vanishes the cone is one-sided there, and a positive Q on δθ_i ≡ 0 certifies nothing; a
// negative one still shows a descent direction.
void RequireStrictComplementarity(const Verification& verification, double scale,
                                  SecondOrder& result) {
  for (const ArcMultiplier& m : verification.arc_multipliers) {
    if (m.eta_min > kMultiplierSignTolerance * scale) continue;
    if (result.verdict == SecondOrderVerdict::kLocalMin) {
      result.verdict = SecondOrderVerdict::kDegenerate;
      result.reason += fmt::format(
          "; η reaches {:.3g} on the boundary arc {} (t in [{:.6g}, {:.6g}]): the constraint is "
          "only weakly active there, where δθ ≡ 0 does not decide",
          m.eta_min, m.face.name(), m.t0, m.t1);
    }
    return;
  }
}

std::string HeldDescription(const SecondOrder& result) {
  if (result.held_arcs == 0 && result.held_ends == 0) return "";
  return fmt::format("critical cone: δθ ≡ 0 on {} boundary arc(s), δθ = 0 at {} held end(s); ",
                     result.held_arcs, result.held_ends);
}

}  // namespace

SecondOrder AnalyzeSecondOrder(const ShootingProblem& problem, const Extremal& extremal,
                               const SecondOrderOptions& options) {
  SecondOrder result;
  const Eigen::MatrixXd rows = BoundaryTangentRows(problem.bc);
  result.test = TestFor(rows);
  if (!extremal.converged()) {
    result.reason = "the extremal is not verified";
    return result;
  }
  const ArcStructure& structure = extremal.structure;
  const double scale = std::max(1.0, extremal.nodes.bottomRows<5>().cwiseAbs().maxCoeff());
  const HeldEndRows held_ends = HeldEnds(structure, extremal.verification, scale);
  for (const Arc& arc : structure.arcs) result.held_arcs += arc.kind == ArcKind::kBoundary;
  result.held_ends = held_ends.count;
  ShootingProblem own = problem;
  own.segments = static_cast<int>(extremal.nodes.cols()) - 1;
  SecondOrderOptions scan_options = options;
  if (!structure.unconstrained()) scan_options.scan_horizon = 0.0;
  result.scan = ScanConjugateTimes(own, structure, extremal.nodes, scan_options);
  if (!result.scan.integrated) {
    result.reason = result.scan.message;
    return result;
  }
  if (!result.scan.times.empty()) result.first_conjugate_time = result.scan.times.front();
  const bool conjugate_on_horizon =
      result.first_conjugate_time && *result.first_conjugate_time <= problem.horizon * (1 + 1e-8);
  if (!conjugate_on_horizon) {
    MarginOnTangentSpace(structure, extremal.nodes, rows, held_ends, result);
  }
  DecideVerdict(problem.horizon, result);
  result.reason = HeldDescription(result) + result.reason;
  RequireStrictComplementarity(extremal.verification, scale, result);
  return result;
}

}  // namespace nauplius::shooting
