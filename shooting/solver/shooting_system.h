// The equations of multiple shooting (docs/methods.md §M1) and of its multi-arc form with the
// leg box as a state constraint (docs/box.md §B4), evaluated with exact Jacobians. Every
// solver works on this one system — Levenberg–Marquardt on Ceres (multiple_shooting.h), the
// continuation's Gauss–Newton corrector (continuation/), the second-order analysis — so they
// agree on what a solution is.
//
// Unknowns: the node values z_k (10 each, k = 0..K) and the junction times τ_1..τ_{A−1}.
// Rows, in groups (a group is one Ceres residual block):
//   segment k:        w ⊙ (z_{k+1} − Φ_k(z_k))            (10 rows; eq. M1)
//                     on a boundary arc of face (i, b) the p_θi row is w·P_i(z_{k+1})   (B5)
//   node conditions:  θ_i(z) − b and P_i(z) at entries of boundary arcs (and at t = 0 when
//                     the first arc is one)                                             (B4)
//   boundary:         W(A0 z_0 + AT z_K − b) after the end-face replacements, and the phase
//                     condition of time-shift-invariant problems                  (M2, B7)
// Φ_k is the flow of H over segment k (without the resting leg on boundary arcs), its
// Jacobian the state-transition matrix, and ∂Φ_k/∂τ = f(Φ_k(z_k))·∂(t_{k+1} − t_k)/∂τ.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/problem/symmetries.h"

namespace nauplius::shooting {

using Vector10 = Eigen::Matrix<double, 10, 1>;
using Matrix10 = Eigen::Matrix<double, 10, 10>;

class FlowPool;

// An equation on one node's values.
struct NodeCondition {
  enum class Kind {
    kThetaOnFace,   // θ_i(z) − bound = 0
    kMomentumZero,  // P_i(z) = ⟨p, F_i(q)⟩ = 0 (the resting leg's control vanishes)
  };
  Kind kind = Kind::kThetaOnFace;
  int node = 0;
  Face face;
};

// A group of rows and the parameter blocks its rows depend on. Parameter ids: node k is k,
// junction τ_a (a = 1..A−1) is K + a.
struct RowGroup {
  int first_row = 0, rows = 0;
  std::vector<int> parameters;
};

// Residuals and, when asked for, each group's Jacobian block per parameter (rows × size of
// the parameter, column-major).
struct SystemEvaluation {
  Eigen::VectorXd residual;
  std::vector<std::vector<Eigen::MatrixXd>> blocks;  // [group][parameter in group order]
  hamiltonian::IntegrationStatus status;             // the first failed segment, if any
  int failed_segment = -1;
  bool ok() const { return status.ok(); }
};

class ShootingSystem {
 public:
  // reference: nodes (10 × (K+1), K = structure.total_segments()) that fix the row weights
  // and the phase condition for the lifetime of the system. threads: segments integrated in
  // parallel. Throws core::InputError for inconsistent sizes or an invalid structure.
  ShootingSystem(const ShootingProblem& problem, const ArcStructure& structure,
                 const Nodes& reference, const hamiltonian::FlowOptions& flow, int threads);
  ~ShootingSystem();
  ShootingSystem(const ShootingSystem&) = delete;
  ShootingSystem& operator=(const ShootingSystem&) = delete;

  const ShootingProblem& problem() const { return problem_; }
  const ArcStructure& structure() const { return structure_; }
  const Gauges& gauges() const { return gauges_; }
  const BoundarySystem& boundary() const { return boundary_; }
  const std::vector<RowGroup>& groups() const { return groups_; }
  const std::vector<NodeCondition>& node_conditions() const { return node_conditions_; }
  int segments() const { return structure_.total_segments(); }
  int junction_count() const { return structure_.arc_count() - 1; }
  int rows() const { return rows_; }
  int parameter_count() const { return segments() + 1 + junction_count(); }
  int parameter_size(int id) const { return id <= segments() ? 10 : 1; }
  bool has_phase() const { return phase_; }
  const Vector10& weights() const { return weights_; }

  // The value v of BC equation `index` (continuation parameter); the right side changes,
  // nothing else.
  void SetEquationValue(int index, double value);
  // Row of `rows()` holding BC equation `index`, and its weight (∂row/∂v = −weight).
  int EquationRow(int index) const;
  double EquationRowWeight(int index) const;

  // Evaluates every row at (nodes, junctions); with `jacobians`, the blocks as well.
  // Integrations run on the configured threads; a failed integration is reported in the
  // evaluation's status (residuals then hold what was computed).
  SystemEvaluation Evaluate(const Nodes& nodes, const std::vector<double>& junctions,
                            bool jacobians) const;
  // The rows from segment ends integrated elsewhere (ends[k] = Φ_k(z_k), the verification's
  // tighter integrations); no Jacobians.
  SystemEvaluation ResidualsFromEnds(const Nodes& nodes, const std::vector<Vector10>& ends) const;
  // The full Jacobian as a dense matrix over all parameters (node values then junctions).
  Eigen::MatrixXd DenseJacobian(const SystemEvaluation& evaluation) const;

  long integrations() const { return integrations_; }

  // What row `row` is, readable ("continuity of z3 at t5", "p_x(T)=0", ...), and its kind.
  enum class RowKind { kContinuity, kNodeCondition, kBoundary, kTransversality, kPhase };
  std::string RowLabel(int row) const;
  RowKind row_kind(int row) const;

  // Residual-only evaluations integrate with the state-transition matrix as well, so they use
  // the same numerical flow map as Jacobian evaluations (slower; for final polishing).
  void set_consistent_map(bool consistent) { consistent_map_ = consistent; }
  bool consistent_map() const { return consistent_map_; }

 private:
  struct SegmentResult;
  void BuildBoundary(const Nodes& reference);
  void BuildNodeConditions();
  void BuildGroups();
  void EvaluateSegment(int k, const Nodes& nodes, const std::vector<double>& junctions,
                       bool jacobians, SegmentResult& result) const;
  SystemEvaluation Assemble(const Nodes& nodes, const std::vector<SegmentResult>& results,
                            bool jacobians) const;
  void SegmentRows(int k, const Nodes& nodes, const SegmentResult& result, bool jacobians,
                   SystemEvaluation& out) const;
  void NodeConditionRows(const Nodes& nodes, bool jacobians, SystemEvaluation& out) const;
  void BoundaryRows(const Nodes& nodes, bool jacobians, SystemEvaluation& out) const;

  ShootingProblem problem_;
  ArcStructure structure_;
  Gauges gauges_;
  BoundarySystem boundary_;
  Vector10 weights_, row_weights_;
  bool phase_ = false;
  Vector10 reference_start_ = Vector10::Zero(), phase_direction_ = Vector10::Zero();
  std::vector<NodeCondition> node_conditions_;
  std::vector<double> node_condition_weights_;
  std::vector<RowGroup> groups_;
  int rows_ = 0;
  int threads_ = 1;
  bool consistent_map_ = true;
  std::unique_ptr<FlowPool> pool_;
  mutable long integrations_ = 0;
};

// The weighted momentum P_i(z) = ⟨p, F_i(q)⟩ and its gradient (10 values), two legs.
double LegMomentum(const Vector10& z, int leg, double* gradient = nullptr);

}  // namespace nauplius::shooting
