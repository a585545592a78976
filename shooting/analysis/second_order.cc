#include "nauplius/shooting/analysis/second_order.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>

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

class SubspaceFlow {
 public:
  explicit SubspaceFlow(const SecondOrderOptions& options)
      : flow_(core::SwimmerModel{2}, FlowOptionsOf(options)) {}

  // Φ(t0 → t1) and z(t1) from z(t0); false on an integration failure (message kept).
  bool Step(double t0, double t1, Vector10& z, Matrix10& stm) {
    Eigen::VectorXd zz = z;
    Eigen::MatrixXd phi;
    const auto status = flow_.Propagate(t0, t1, zz, &phi);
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
  double FunctionAt(const SubspaceState& s, double t) {
    if (t == s.t) return ConjugateFunction(s.y, s.sign, s.trivial);
    Vector10 z = s.z;
    Matrix10 stm;
    if (!Step(s.t, t, z, stm)) return std::numeric_limits<double>::quiet_NaN();
    return ConjugateFunction(stm * s.y, s.sign, s.trivial);
  }
  const std::string& message() const { return message_; }

 private:
  hamiltonian::NormalFlow flow_;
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
double LocateRoot(SubspaceFlow& flow, const SubspaceState& s, double t1) {
  double lo = s.t, hi = t1;
  const double f_lo = ConjugateFunction(s.y, s.sign, s.trivial);
  for (int i = 0; i < 60 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f_mid = flow.FunctionAt(s, mid);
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
// where a conjugate point of even multiplicity may hide.
std::vector<double> DoubleSuspects(const ConjugateScan& scan) {
  std::vector<double> suspects;
  const auto& s = scan.sigma_min;
  double earlier_max = s.empty() ? 0.0 : s[0];
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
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

Generators SymmetryGenerators(const Nodes& nodes) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  const Vector10 z0 = nodes.col(0), zT = nodes.col(nodes.cols() - 1);
  Vector10 f0, fT;
  h.VectorField(z0.data(), f0.data());
  h.VectorField(zT.data(), fT.data());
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
// combinations of generators that satisfy every boundary row and lie in the kernel of Q on V.
Eigen::MatrixXd ZeroModes(const Eigen::MatrixXd& q_v, const Eigen::MatrixXd& rows,
                          const Eigen::MatrixXd& tangent, double scale, const Generators& g,
                          std::vector<std::string>& used) {
  // The time-shift generator satisfies the boundary rows only to the accuracy of the nodes
  // (~1e-9): combinations are taken to 1e-7, and the kernel test below decides.
  const Eigen::MatrixXd combos = NullSpace(Eigen::MatrixXd(rows * g.columns),
                                           static_cast<int>(g.columns.cols()), kGeneratorInV);
  const Eigen::MatrixXd candidates = Orthonormal(g.columns * combos);
  Eigen::MatrixXd modes(tangent.cols(), 0);
  for (int c = 0; c < candidates.cols(); ++c) {
    Eigen::VectorXd in_v = tangent.transpose() * candidates.col(c);
    if ((tangent * in_v - candidates.col(c)).norm() > kGeneratorInV) continue;  // not in V
    in_v.normalize();
    if ((q_v * in_v).norm() > kZeroModeTolerance * scale) continue;  // not a zero mode: kept
    modes.conservativeResize(Eigen::NoChange, modes.cols() + 1);
    modes.col(modes.cols() - 1) = in_v;
  }
  for (int j = 0; j < combos.rows(); ++j) {
    if (modes.cols() > 0 && combos.row(j).norm() > 1e-8) used.push_back(g.names[j]);
  }
  return Orthonormal(modes);
}

Eigen::VectorXd SymmetricEigenvalues(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (m + m.transpose())).eigenvalues();
}

// (M8.4), (M8.5): Q on the admissible variations V (within the ends Jacobi fields can join,
// all of R¹⁰ unless trivial fields exist), symmetry directions removed.
void MarginOnTangentSpace(const Nodes& nodes, const Eigen::MatrixXd& rows, SecondOrder& result) {
  const ConjugateScan& scan = result.scan;
  Eigen::MatrixXd joinable_rows(scan.trivial, 10);  // ⟨λ(T), b⟩ − ⟨λ(0), a⟩ = 0
  Eigen::MatrixXd all_rows = rows;
  if (scan.trivial > 0) {  // (blocks of empty matrices are undefined behaviour)
    joinable_rows << -scan.trivial_start.transpose(), scan.trivial_end.transpose();
    all_rows.conservativeResize(rows.rows() + scan.trivial, Eigen::NoChange);
    all_rows.bottomRows(scan.trivial) = joinable_rows;
  }
  const Eigen::MatrixXd joinable = NullSpace(joinable_rows, 10);
  const Eigen::MatrixXd q_joinable =
      joinable.transpose() *
      SecondVariationResponse(scan.segment_stms, scan.trivial_start, joinable);
  if (!q_joinable.allFinite()) return;
  result.form_computed = true;
  result.asymmetry =
      (q_joinable - q_joinable.transpose()).norm() / std::max(q_joinable.norm(), 1e-300);
  const double scale = std::max(SymmetricEigenvalues(q_joinable).cwiseAbs().maxCoeff(), 1e-300);
  const Eigen::MatrixXd tangent = NullSpace(all_rows, 10);
  result.variations = static_cast<int>(tangent.cols());
  result.basis = tangent;
  if (tangent.cols() == 0) return;
  result.form =
      tangent.transpose() * SecondVariationResponse(scan.segment_stms, scan.trivial_start, tangent);
  const Eigen::MatrixXd modes = ZeroModes(result.form, all_rows, tangent, scale,
                                          SymmetryGenerators(nodes), result.symmetries);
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

// One sub-step of the scan: Φ over it, a located sign change of f, the segment products.
struct ScanStep {
  int index = 0;
  double t1 = 0.0;
  bool inside_horizon = true;  // the sub-step belongs to a shooting segment of [0, T]
  bool ends_segment = false;
};

void RecordSample(const SubspaceState& state, double horizon, ConjugateScan& scan) {
  scan.sample_times.push_back(state.t);
  scan.f.push_back(ConjugateFunction(state.y, state.sign, state.trivial));
  scan.sigma_min.push_back(SigmaMin(state.y, state.trivial));
  if (state.trivial > 0) {
    scan.trivial_drift =
        std::max(scan.trivial_drift, state.y.topLeftCorner(5, state.trivial).norm());
  }
  if (std::abs(state.t - horizon) <= 1e-12 * horizon) scan.sigma_min_at_end = scan.sigma_min.back();
}

ConjugateScan ScanFrom(const ShootingProblem& problem, const Nodes& nodes,
                       const SecondOrderOptions& options, const InitialBasis& basis,
                       SubspaceFlow& flow) {
  ConjugateScan scan;
  scan.trivial = basis.trivial;
  const int segments = static_cast<int>(nodes.cols()) - 1;
  const int per_segment = std::max(1, options.substeps_per_segment);
  const double step = problem.horizon / (segments * per_segment);
  const double scan_end = std::max(problem.horizon, options.scan_horizon);
  SubspaceState state;
  state.trivial = basis.trivial;
  state.z = nodes.col(0);
  state.y << Eigen::Matrix<double, 5, 5>::Zero(), basis.directions;
  Eigen::Matrix<double, 10, Eigen::Dynamic> trivial_fields = state.y.leftCols(basis.trivial);
  scan.trivial_start = basis.directions.leftCols(basis.trivial);
  Matrix10 segment_stm = Matrix10::Identity();
  const int steps = static_cast<int>(std::ceil(scan_end / step - 1e-9));
  for (int i = 0; i < steps; ++i) {
    const ScanStep at{i, std::min(scan_end, (i + 1) * step), i / per_segment < segments,
                      (i + 1) % per_segment == 0};
    // On [0, T] every shooting segment starts again from its own node (the verified values);
    // beyond T the flow continues from z(T).
    if (i % per_segment == 0 && at.inside_horizon) state.z = nodes.col(i / per_segment);
    Vector10 z = state.z;
    Matrix10 stm;
    if (!flow.Step(state.t, at.t1, z, stm)) {
      scan.message = flow.message();
      return scan;
    }
    const Subspace y1 = stm * state.y;
    const double f0 = ConjugateFunction(state.y, state.sign, state.trivial);
    const double f1 = ConjugateFunction(y1, state.sign, state.trivial);
    // Near t = 0 the q-block vanishes to high order (σ_min ~ t⁵ for growth (2,3,5)): its sign is
    // rounding until σ_min is resolved; no conjugate time lies there (short arcs minimize).
    const bool resolved = !scan.sigma_min.empty() && scan.sigma_min.back() >= kResolvedSigma;
    if (resolved && (f0 < 0.0) != (f1 < 0.0)) scan.times.push_back(LocateRoot(flow, state, at.t1));
    if (at.inside_horizon) {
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
    RecordSample(state, problem.horizon, scan);
  }
  // Blocks of an empty matrix offset a null pointer (undefined behaviour, clang's UBSan).
  if (basis.trivial > 0) scan.trivial_end = trivial_fields.bottomRows<5>();
  scan.double_suspects = DoubleSuspects(scan);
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
  SubspaceFlow flow(options);
  const InitialBasis basis = TrivialCandidates(nodes, problem.horizon, flow);
  ConjugateScan scan = ScanFrom(problem, nodes, options, basis, flow);
  if (scan.integrated && scan.trivial > 0 && scan.trivial_drift > kTrivialFieldDrift) {
    // The candidates did not stay trivial: an ordinary extremal with a small singular value.
    InitialBasis plain = basis;
    plain.trivial = 0;
    scan = ScanFrom(problem, nodes, options, plain, flow);
  }
  return scan;
}

Eigen::MatrixXd SecondVariationResponse(const std::vector<Matrix10>& segment_stms,
                                        const Eigen::MatrixXd& trivial_start,
                                        const Eigen::MatrixXd& ends) {
  const int segments = static_cast<int>(segment_stms.size());
  const int unknowns = 10 * (segments + 1);
  const int trivial = static_cast<int>(trivial_start.cols());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(segments) * 110 + 10 + 5 * trivial);
  for (int k = 0; k < segments; ++k) {  // J(t_{k+1}) − Φ_k J(t_k) = 0
    for (int i = 0; i < 10; ++i) {
      entries.emplace_back(10 * k + i, 10 * (k + 1) + i, 1.0);
      for (int j = 0; j < 10; ++j)
        entries.emplace_back(10 * k + i, 10 * k + j, -segment_stms[k](i, j));
    }
  }
  const int ends_row = 10 * segments;
  for (int i = 0; i < 5; ++i) {
    entries.emplace_back(ends_row + i, i, 1.0);                      // δq(0) = a
    entries.emplace_back(ends_row + 5 + i, 10 * segments + i, 1.0);  // δq(T) = b
  }
  for (int j = 0; j < trivial; ++j) {  // gauge: no trivial field in δp(0)
    for (int i = 0; i < 5; ++i) entries.emplace_back(unknowns + j, 5 + i, trivial_start(i, j));
  }
  Eigen::SparseMatrix<double> block_system(unknowns + trivial, unknowns);
  block_system.setFromTriplets(entries.begin(), entries.end());
  block_system.makeCompressed();
  Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr(block_system);
  Eigen::MatrixXd response =
      Eigen::MatrixXd::Constant(10, ends.cols(), std::numeric_limits<double>::quiet_NaN());
  if (qr.info() != Eigen::Success || qr.rank() < unknowns) return response;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns + trivial, ends.cols());
  rhs.middleRows(ends_row, 10) = ends;
  const Eigen::MatrixXd fields = qr.solve(rhs);
  // Column j: the Jacobi field with (a, b) = ends_j; Q (a, b) = 2 (−δp(0), δp(T)) by (M8.1),
  // (M8.3).
  response.topRows<5>() = -2.0 * fields.middleRows(5, 5);
  response.bottomRows<5>() = 2.0 * fields.middleRows(10 * segments + 5, 5);
  return response;
}

}  // namespace nauplius::shooting

namespace nauplius::shooting {

SecondOrder AnalyzeSecondOrder(const ShootingProblem& problem, const Extremal& extremal,
                               const SecondOrderOptions& options) {
  SecondOrder result;
  const Eigen::MatrixXd rows = BoundaryTangentRows(problem.bc);
  result.test = TestFor(rows);
  if (!extremal.structure.unconstrained()) {
    result.reason = "boundary arcs or pinned ends (the box): not analyzed";
    return result;
  }
  if (!extremal.converged()) {
    result.reason = "the extremal is not verified";
    return result;
  }
  ShootingProblem own = problem;
  own.segments = static_cast<int>(extremal.nodes.cols()) - 1;
  result.scan = ScanConjugateTimes(own, extremal.nodes, options);
  if (!result.scan.integrated) {
    result.reason = result.scan.message;
    return result;
  }
  if (!result.scan.times.empty()) result.first_conjugate_time = result.scan.times.front();
  const bool conjugate_on_horizon =
      result.first_conjugate_time && *result.first_conjugate_time <= problem.horizon * (1 + 1e-8);
  if (!conjugate_on_horizon) MarginOnTangentSpace(extremal.nodes, rows, result);
  DecideVerdict(problem.horizon, result);
  return result;
}

}  // namespace nauplius::shooting
