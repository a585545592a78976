#include "nauplius/shooting/solver/shooting_system.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/hamiltonian/normal_hamiltonian.h"
#include "nauplius/shooting/solver/flow_pool.h"

namespace nauplius::shooting {

namespace {

constexpr int kMomentumRowOffset = 5;  // p_c sits at index 5 + c of z

const hamiltonian::NormalHamiltonian& FullHamiltonian() {
  static const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  return h;
}

// Index of the BC row that involves p_c at the given end (a transversality row), or −1.
int TransversalityRow(const BoundarySystem& system, int component, bool at_end) {
  const int pc = kMomentumRowOffset + component;
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) continue;
    if ((at_end ? system.end(r, pc) : system.start(r, pc)) != 0.0) return r;
  }
  return -1;
}

void ClearRow(BoundarySystem& system, int row, const std::string& label) {
  system.start.row(row).setZero();
  system.end.row(row).setZero();
  system.rhs[row] = 0.0;
  system.labels[row] = label;
}

}  // namespace

double LegMomentum(const Vector10& z, int leg, double* gradient) {
  if (gradient) FullHamiltonian().MomentumGradient(z.data(), leg, gradient);
  return FullHamiltonian().Momentum(z.data(), leg);
}

struct ShootingSystem::SegmentResult {
  Vector10 end;
  Vector10 field_at_end;
  Matrix10 stm;
  hamiltonian::IntegrationStatus status;
};

ShootingSystem::ShootingSystem(const ShootingProblem& problem, const ArcStructure& structure,
                               const Nodes& reference, const hamiltonian::FlowOptions& flow,
                               int threads)
    : problem_(problem),
      structure_(structure),
      threads_(threads),
      pool_(std::make_unique<FlowPool>(core::SwimmerModel{2}, flow)) {
  problem_.Validate();
  structure_.Validate(problem_.horizon);
  if (threads < 1 || threads > core::kMaxThreads) {
    throw core::InputError(fmt::format("--threads must be between 1 and {}", core::kMaxThreads));
  }
  if (reference.cols() != structure_.total_segments() + 1) {
    throw core::InputError(fmt::format("shooting nodes: {} columns for {} segments",
                                       reference.cols(), structure_.total_segments()));
  }
  const bool pinned = !structure_.unconstrained();
  gauges_ = ChooseGauges(problem_.bc, pinned, structure_.pins_ends());
  const Vector10 scales = ResidualScales(reference);
  weights_ = scales.cwiseInverse();
  BuildBoundary(reference);
  BuildNodeConditions();
  BuildGroups();
}

ShootingSystem::~ShootingSystem() = default;

// The BC rows of docs/box.md eq. B7: a boundary arc at an end drops the transversality
// condition of its leg there (an endpoint multiplier replaces it); an end face replaces it by
// θ_i(end) = bound. Then the row weights and the phase condition (eq. M2).
void ShootingSystem::BuildBoundary(const Nodes& reference) {
  boundary_ = problem_.bc.System();
  const int last = structure_.arc_count() - 1;
  auto drop = [&](int leg, bool at_end) {
    const int row = TransversalityRow(boundary_, 3 + leg, at_end);
    if (row >= 0)
      ClearRow(boundary_, row, fmt::format("(endpoint multiplier of theta{})", leg + 1));
  };
  if (structure_.arcs[0].kind == ArcKind::kBoundary) drop(structure_.arcs[0].face.leg, false);
  if (structure_.arcs[last].kind == ArcKind::kBoundary) drop(structure_.arcs[last].face.leg, true);
  for (const EndFace& end_face : structure_.end_faces) {
    const int c = 3 + end_face.face.leg;
    const int row = TransversalityRow(boundary_, c, end_face.at_end);
    if (row < 0) continue;  // already replaced (a coupled leg on the face at both ends)
    ClearRow(boundary_, row,
             fmt::format("{}({})={}", ComponentName(c), end_face.at_end ? "T" : "0",
                         end_face.face.name()));
    (end_face.at_end ? boundary_.end : boundary_.start)(row, c) = 1.0;
    boundary_.rhs[row] = end_face.face.bound();
    boundary_.transversality[row] = false;
  }
  row_weights_ = BoundaryRowScales(boundary_, ResidualScales(reference)).cwiseInverse();
  reference_start_ = reference.col(0);
  if (gauges_.time_shift_phase) {
    Vector10 g;
    FullHamiltonian().VectorField(reference_start_.data(), g.data());
    g[core::kX] = g[core::kY] = 0.0;
    for (int index : gauges_.held) g[index] = 0.0;
    const double norm = g.cwiseProduct(weights_).norm();
    if (norm > 0.0) {
      phase_direction_ = g.cwiseProduct(weights_).cwiseProduct(weights_) / norm;
      phase_ = true;
    }
  }
}

// θ_i = bound and P_i = 0 where a boundary arc begins (eq. B4).
void ShootingSystem::BuildNodeConditions() {
  for (int a = 0; a < structure_.arc_count(); ++a) {
    const Arc& arc = structure_.arcs[a];
    if (arc.kind != ArcKind::kBoundary) continue;
    const int node = structure_.first_segment(a);
    node_conditions_.push_back({NodeCondition::Kind::kThetaOnFace, node, arc.face});
    node_conditions_.push_back({NodeCondition::Kind::kMomentumZero, node, arc.face});
  }
  for (const NodeCondition& c : node_conditions_) {
    const int index =
        c.kind == NodeCondition::Kind::kThetaOnFace ? 3 + c.face.leg : 5 + 3 + c.face.leg;
    node_condition_weights_.push_back(weights_[index]);
  }
}

void ShootingSystem::BuildGroups() {
  const int segments = structure_.total_segments();
  int row = 0;
  for (int k = 0; k < segments; ++k) {
    RowGroup group{row, 10, {k, k + 1}};
    const int a = structure_.arc_of_segment(k);
    if (a >= 1) group.parameters.push_back(segments + a);
    if (a + 1 <= structure_.arc_count() - 1) group.parameters.push_back(segments + a + 1);
    groups_.push_back(group);
    row += 10;
  }
  for (const NodeCondition& c : node_conditions_) {
    groups_.push_back(RowGroup{row, 1, {c.node}});
    row += 1;
  }
  groups_.push_back(RowGroup{row, 10 + (phase_ ? 1 : 0), {0, segments}});
  row += groups_.back().rows;
  rows_ = row;
}

void ShootingSystem::SetEquationValue(int index, double value) {
  problem_.bc.SetValue(index, value);
  const int row = boundary_.equation_row.at(static_cast<std::size_t>(index));
  // A row an end face replaced is no longer this equation (cannot happen for value rows).
  boundary_.rhs[row] = value;
}

int ShootingSystem::EquationRow(int index) const {
  return groups_.back().first_row + boundary_.equation_row.at(static_cast<std::size_t>(index));
}

double ShootingSystem::EquationRowWeight(int index) const {
  return row_weights_[boundary_.equation_row.at(static_cast<std::size_t>(index))];
}

void ShootingSystem::EvaluateSegment(int k, const Nodes& nodes,
                                     const std::vector<double>& junctions, bool jacobians,
                                     SegmentResult& result) const {
  const int a = structure_.arc_of_segment(k);
  const int m = structure_.arcs[a].segments;
  const int j = k - structure_.first_segment(a);
  const double t0 = a == 0 ? 0.0 : junctions[a - 1];
  const double t1 = a + 1 == structure_.arc_count() ? problem_.horizon : junctions[a];
  const double start = t0 + (t1 - t0) * j / m, end = t0 + (t1 - t0) * (j + 1) / m;
  auto flow = pool_->Acquire(structure_.active_legs(a));
  result.end = nodes.col(k);
  // With consistent_map, residual-only evaluations integrate with Φ too: one numerical flow
  // map for residuals and Jacobians (docs/methods.md, "Consistent map"), which Gauss–Newton
  // needs to go below ~1e-10; otherwise they take the 4× cheaper flow without Φ.
  const bool with_stm = jacobians || consistent_map_;
  result.status =
      flow->Propagate(start, end, result.end.data(), with_stm ? result.stm.data() : nullptr);
  if (result.status.ok() && jacobians) {
    flow->hamiltonian().VectorField(result.end.data(), result.field_at_end.data());
  }
}

void ShootingSystem::SegmentRows(int k, const Nodes& nodes, const SegmentResult& result,
                                 bool jacobians, SystemEvaluation& out) const {
  const RowGroup& group = groups_[k];
  const int a = structure_.arc_of_segment(k);
  const Arc& arc = structure_.arcs[a];
  const int override_row = arc.kind == ArcKind::kBoundary ? 5 + 3 + arc.face.leg : -1;
  const Vector10 next = nodes.col(k + 1);
  Eigen::Ref<Eigen::VectorXd> r = out.residual.segment(group.first_row, 10);
  r = weights_.cwiseProduct(next - result.end);
  double gradient[10] = {};
  if (override_row >= 0) {
    r[override_row] = weights_[override_row] * LegMomentum(next, arc.face.leg, gradient);
  }
  if (!jacobians) return;
  std::vector<Eigen::MatrixXd>& blocks = out.blocks[k];
  blocks[0] = -(weights_.asDiagonal() * result.stm);
  blocks[1] = Matrix10(weights_.asDiagonal());
  if (override_row >= 0) {
    blocks[0].row(override_row).setZero();
    for (int c = 0; c < 10; ++c) blocks[1](override_row, c) = weights_[override_row] * gradient[c];
  }
  // ∂r/∂τ: the segment's length is (τ_{a+1} − τ_a)/m, and ∂Φ/∂length = f(Φ).
  const double inverse_m = 1.0 / arc.segments;
  Vector10 dtau = -weights_.cwiseProduct(result.field_at_end) * inverse_m;
  if (override_row >= 0) dtau[override_row] = 0.0;
  std::size_t slot = 2;
  if (a >= 1) blocks[slot++] = -dtau;  // τ_a: the length shrinks as τ_a grows
  if (a + 1 <= structure_.arc_count() - 1) blocks[slot++] = dtau;
}

void ShootingSystem::NodeConditionRows(const Nodes& nodes, bool jacobians,
                                       SystemEvaluation& out) const {
  const int first_group = structure_.total_segments();
  for (std::size_t c = 0; c < node_conditions_.size(); ++c) {
    const NodeCondition& condition = node_conditions_[c];
    const RowGroup& group = groups_[first_group + c];
    const Vector10 z = nodes.col(condition.node);
    const double w = node_condition_weights_[c];
    Eigen::MatrixXd block = Eigen::MatrixXd::Zero(1, 10);
    if (condition.kind == NodeCondition::Kind::kThetaOnFace) {
      const int index = 3 + condition.face.leg;
      out.residual[group.first_row] = w * (z[index] - condition.face.bound());
      block(0, index) = w;
    } else {
      double gradient[10];
      out.residual[group.first_row] = w * LegMomentum(z, condition.face.leg, gradient);
      for (int i = 0; i < 10; ++i) block(0, i) = w * gradient[i];
    }
    if (jacobians) out.blocks[first_group + c][0] = block;
  }
}

void ShootingSystem::BoundaryRows(const Nodes& nodes, bool jacobians, SystemEvaluation& out) const {
  const RowGroup& group = groups_.back();
  const Vector10 z0 = nodes.col(0), zT = nodes.col(nodes.cols() - 1);
  out.residual.segment(group.first_row, 10) =
      row_weights_.asDiagonal() * (boundary_.start * z0 + boundary_.end * zT - boundary_.rhs);
  if (phase_) out.residual[group.first_row + 10] = phase_direction_.dot(z0 - reference_start_);
  if (!jacobians) return;
  Eigen::MatrixXd start = Eigen::MatrixXd::Zero(group.rows, 10);
  Eigen::MatrixXd end = Eigen::MatrixXd::Zero(group.rows, 10);
  start.topRows(10) = row_weights_.asDiagonal() * boundary_.start;
  end.topRows(10) = row_weights_.asDiagonal() * boundary_.end;
  if (phase_) start.row(10) = phase_direction_.transpose();
  out.blocks.back()[0] = start;
  out.blocks.back()[1] = end;
}

SystemEvaluation ShootingSystem::Evaluate(const Nodes& nodes, const std::vector<double>& junctions,
                                          bool jacobians) const {
  const int segments = structure_.total_segments();
  NAUPLIUS_DEMAND(nodes.cols() == segments + 1, "node count matches the structure");
  NAUPLIUS_DEMAND(static_cast<int>(junctions.size()) == junction_count(),
                  "junction count matches the structure");
  std::vector<SegmentResult> results(segments);
  core::ParallelFor(segments, std::min(threads_, segments),
                    [&](int k) { EvaluateSegment(k, nodes, junctions, jacobians, results[k]); });
  integrations_ += segments;
  return Assemble(nodes, results, jacobians);
}

SystemEvaluation ShootingSystem::ResidualsFromEnds(const Nodes& nodes,
                                                   const std::vector<Vector10>& ends) const {
  const int segments = structure_.total_segments();
  NAUPLIUS_DEMAND(nodes.cols() == segments + 1 && static_cast<int>(ends.size()) == segments,
                  "node and end counts match the structure");
  std::vector<SegmentResult> results(segments);
  for (int k = 0; k < segments; ++k) results[k].end = ends[k];
  return Assemble(nodes, results, false);
}

SystemEvaluation ShootingSystem::Assemble(const Nodes& nodes,
                                          const std::vector<SegmentResult>& results,
                                          bool jacobians) const {
  SystemEvaluation out;
  out.residual = Eigen::VectorXd::Zero(rows_);
  if (jacobians) {
    out.blocks.resize(groups_.size());
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      out.blocks[g].resize(groups_[g].parameters.size());
    }
  }
  for (int k = 0; k < static_cast<int>(results.size()); ++k) {
    if (!results[k].status.ok() && out.status.ok()) {
      out.status = results[k].status;
      out.failed_segment = k;
    }
    if (results[k].status.ok()) SegmentRows(k, nodes, results[k], jacobians, out);
  }
  NodeConditionRows(nodes, jacobians, out);
  BoundaryRows(nodes, jacobians, out);
  return out;
}

ShootingSystem::RowKind ShootingSystem::row_kind(int row) const {
  const int segments = structure_.total_segments();
  if (row < 10 * segments) return RowKind::kContinuity;
  row -= 10 * segments;
  if (row < static_cast<int>(node_conditions_.size())) return RowKind::kNodeCondition;
  row -= static_cast<int>(node_conditions_.size());
  if (row >= 10) return RowKind::kPhase;
  return boundary_.transversality[row] ? RowKind::kTransversality : RowKind::kBoundary;
}

std::string ShootingSystem::RowLabel(int row) const {
  const int segments = structure_.total_segments();
  if (row < 10 * segments) {
    const int k = row / 10, i = row % 10;
    const Arc& arc = structure_.arcs[structure_.arc_of_segment(k)];
    if (arc.kind == ArcKind::kBoundary && i == 5 + 3 + arc.face.leg) {
      return fmt::format("P{}=0 at node {} (boundary arc {})", arc.face.leg + 1, k + 1,
                         arc.face.name());
    }
    return fmt::format("continuity of z{} at t{}", i + 1, k + 1);
  }
  row -= 10 * segments;
  if (row < static_cast<int>(node_conditions_.size())) {
    const NodeCondition& c = node_conditions_[row];
    return c.kind == NodeCondition::Kind::kThetaOnFace
               ? fmt::format("{} at node {} (arc entry)", c.face.name(), c.node)
               : fmt::format("P{}=0 at node {} (arc entry)", c.face.leg + 1, c.node);
  }
  row -= static_cast<int>(node_conditions_.size());
  return row >= 10 ? std::string("phase condition") : boundary_.labels[row];
}

Eigen::MatrixXd ShootingSystem::DenseJacobian(const SystemEvaluation& evaluation) const {
  const int segments = structure_.total_segments();
  const int columns = 10 * (segments + 1) + junction_count();
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(rows_, columns);
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const RowGroup& group = groups_[g];
    for (std::size_t p = 0; p < group.parameters.size(); ++p) {
      const int id = group.parameters[p];
      const int column = id <= segments ? 10 * id : 10 * (segments + 1) + (id - segments - 1);
      const Eigen::MatrixXd& block = evaluation.blocks[g][p];
      if (block.size() == 0) continue;  // a failed segment
      jacobian.block(group.first_row, column, block.rows(), block.cols()) = block;
    }
  }
  return jacobian;
}

}  // namespace nauplius::shooting
