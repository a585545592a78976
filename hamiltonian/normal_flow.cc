#include "nauplius/hamiltonian/normal_flow.h"

#include <Eigen/Core>
#include <cstring>
#include <vector>

#include "nauplius/core/errors.h"

namespace nauplius::hamiltonian {

namespace {

// C = A·B for d×d column-major matrices (fixed size for the two-leg case: no allocation, and
// the compiler unrolls it).
void MultiplySquare(int d, const double* a, const double* b, double* c) {
  if (d == 10) {
    using M = Eigen::Matrix<double, 10, 10>;
    // lazyProduct: coefficient-based; Eigen's GEMM path is slower at this size.
    Eigen::Map<M>(c).noalias() = Eigen::Map<const M>(a).lazyProduct(Eigen::Map<const M>(b));
    return;
  }
  for (int j = 0; j < d; ++j) {
    for (int i = 0; i < d; ++i) c[i + d * j] = 0.0;
    for (int k = 0; k < d; ++k) {
      const double bkj = b[k + d * j];
      for (int i = 0; i < d; ++i) c[i + d * j] += a[i + d * k] * bkj;
    }
  }
}

// dz/dt = f(z) with its exact Jacobian (for BDF's Newton iteration).
class VectorFieldProblem : public OdeProblem {
 public:
  explicit VectorFieldProblem(const NormalHamiltonian& h) : h_(h), f_(h.dim()) {}
  int dim() const override { return h_.dim(); }
  int Rhs(double, const double* z, double* f) override {
    h_.VectorField(z, f);
    return 0;
  }
  bool has_jacobian() const override { return true; }
  int Jacobian(double, const double* z, double* jacobian) override {
    h_.VectorFieldAndJacobian(z, f_.data(), jacobian);
    return 0;
  }

 protected:
  const NormalHamiltonian& h_;
  std::vector<double> f_;  // scratch for the field when only the Jacobian is wanted
};

// The flow, optionally with the energy quadrature ∫ Σ P_i².
class PlainFlowProblem final : public VectorFieldProblem {
 public:
  explicit PlainFlowProblem(const NormalHamiltonian& h)
      : VectorFieldProblem(h), u_(h.model().legs) {}
  bool with_energy = false;
  int quadrature_dim() const override { return with_energy ? 1 : 0; }
  int QuadratureRhs(double, const double* z, double* q) override {
    h_.Controls(z, u_.data());
    q[0] = 0.0;
    for (double u : u_) q[0] += u * u;
    return 0;
  }

 private:
  std::vector<double> u_;
};

// y = (z, Φ_RC): dz/dt = f(z), dΦ/dt = J(z) Φ, where only the block Φ_RC is integrated.
// f does not depend on (x, y) (docs/model.md §2), so Φ's x and y columns stay unit vectors, and
// p_x, p_y are constant, so Φ's p_x and p_y rows stay unit rows. R = C = every index except
// those; for two legs this integrates 10 + 8·8 = 74 values instead of 110, and CVODES' cost
// per step is proportional to that dimension (benchmarks/README.md).
class AugmentedFlowProblem final : public OdeProblem {
 public:
  explicit AugmentedFlowProblem(const NormalHamiltonian& h)
      : h_(h),
        d_(h.dim()),
        m_(d_ - 2),
        jacobian_(std::size_t(d_) * d_),
        full_(std::size_t(d_) * d_),
        product_(std::size_t(d_) * d_) {
    const int state = h.state_dim();
    for (int i = 0; i < d_; ++i) {
      if (i != core::kX && i != core::kY) columns_.push_back(i);
      if (i != state + core::kX && i != state + core::kY) rows_.push_back(i);
    }
  }
  int dim() const override { return d_ + m_ * m_; }

  // Loads Φ(t0) = I into the reduced block of y.
  void SetIdentity(double* y) const {
    for (int c = 0; c < m_; ++c) {
      for (int r = 0; r < m_; ++r) y[d_ + r + m_ * c] = rows_[r] == columns_[c] ? 1.0 : 0.0;
    }
  }
  // The full d×d Φ from the reduced block of y.
  void Expand(const double* y, double* stm) const {
    for (int j = 0; j < d_ * d_; ++j) stm[j] = (j % (d_ + 1) == 0) ? 1.0 : 0.0;
    for (int c = 0; c < m_; ++c) {
      for (int r = 0; r < m_; ++r) stm[rows_[r] + d_ * columns_[c]] = y[d_ + r + m_ * c];
    }
  }

  int Rhs(double, const double* y, double* ydot) override {
    h_.VectorFieldAndJacobian(y, ydot, jacobian_.data());
    Expand(y, full_.data());
    MultiplySquare(d_, jacobian_.data(), full_.data(), product_.data());
    for (int c = 0; c < m_; ++c) {
      for (int r = 0; r < m_; ++r) ydot[d_ + r + m_ * c] = product_[rows_[r] + d_ * columns_[c]];
    }
    return 0;
  }

 private:
  const NormalHamiltonian& h_;
  int d_, m_;
  std::vector<int> rows_, columns_;
  std::vector<double> jacobian_, full_, product_;
};

// CVODES forward sensitivities: s_j' = J(z) s_j for the d columns of Φ.
class StaggeredFlowProblem final : public VectorFieldProblem {
 public:
  explicit StaggeredFlowProblem(const NormalHamiltonian& h)
      : VectorFieldProblem(h), d_(h.dim()), jacobian_(std::size_t(d_) * d_) {}
  int sensitivity_count() const override { return d_; }
  int SensitivityRhs(double, const double* z, int count, const double* const* s,
                     double* const* sdot) override {
    h_.VectorFieldAndJacobian(z, f_.data(), jacobian_.data());
    for (int j = 0; j < count; ++j) {
      for (int i = 0; i < d_; ++i) sdot[j][i] = 0.0;
      for (int k = 0; k < d_; ++k) {
        const double skj = s[j][k];
        for (int i = 0; i < d_; ++i) sdot[j][i] += jacobian_[i + d_ * k] * skj;
      }
    }
    return 0;
  }

 private:
  int d_;
  std::vector<double> jacobian_;
};

}  // namespace

// Heap-held and never moved, so the problems' references to `hamiltonian` stay valid when the
// NormalFlow that owns this is moved (a defaulted move of a flow holding them by value would
// leave them pointing into the moved-from object).
struct NormalFlow::Problems {
  Problems(const core::SwimmerModel& model, unsigned active_legs)
      : hamiltonian(model, active_legs),
        plain(hamiltonian),
        augmented(hamiltonian),
        staggered(hamiltonian),
        y(std::size_t(hamiltonian.dim()) * (hamiltonian.dim() + 1)) {}
  Problems(const Problems&) = delete;
  Problems& operator=(const Problems&) = delete;
  NormalHamiltonian hamiltonian;
  PlainFlowProblem plain;
  AugmentedFlowProblem augmented;
  StaggeredFlowProblem staggered;
  std::vector<double> y;  // augmented state buffer
};

NormalFlow::NormalFlow(const core::SwimmerModel& model, const FlowOptions& options)
    : options_(options),
      solver_(options.integrator),
      problems_(std::make_unique<Problems>(model, options.active_legs)) {}

const NormalHamiltonian& NormalFlow::hamiltonian() const { return problems_->hamiltonian; }

NormalFlow::~NormalFlow() = default;
NormalFlow::NormalFlow(NormalFlow&&) noexcept = default;
NormalFlow& NormalFlow::operator=(NormalFlow&&) noexcept = default;

void NormalFlow::set_options(const FlowOptions& options) {
  solver_.set_options(options.integrator);
  if (options.active_legs != options_.active_legs) {
    problems_ = std::make_unique<Problems>(hamiltonian().model(), options.active_legs);
  }
  options_ = options;
}

IntegrationStatus NormalFlow::Propagate(double t0, double t1, double* z, double* stm) {
  const int d = dim();
  if (stm == nullptr) {
    problems_->plain.with_energy = false;
    return solver_.Integrate(problems_->plain, t0, t1, z);
  }
  if (options_.sensitivity_method == SensitivityMethod::kStaggered) {
    for (int j = 0; j < d * d; ++j) stm[j] = (j % (d + 1) == 0) ? 1.0 : 0.0;
    return solver_.Integrate(problems_->staggered, t0, t1, z, stm);
  }
  double* y = problems_->y.data();
  std::memcpy(y, z, sizeof(double) * d);
  problems_->augmented.SetIdentity(y);
  const IntegrationStatus status = solver_.Integrate(problems_->augmented, t0, t1, y);
  std::memcpy(z, y, sizeof(double) * d);
  problems_->augmented.Expand(y, stm);
  return status;
}

IntegrationStatus NormalFlow::Propagate(double t0, double t1, Eigen::VectorXd& z,
                                        Eigen::MatrixXd* stm) {
  if (z.size() != dim()) {
    throw core::InputError("flow state must have " + std::to_string(dim()) + " values, got " +
                           std::to_string(z.size()));
  }
  if (stm) stm->resize(dim(), dim());
  return Propagate(t0, t1, z.data(), stm ? stm->data() : nullptr);
}

IntegrationStatus NormalFlow::Trace(double t0, double t1, double* z, const OutputRequest& output,
                                    double* energy) {
  problems_->plain.with_energy = energy != nullptr;
  return solver_.Integrate(problems_->plain, t0, t1, z, nullptr, energy, &output);
}

}  // namespace nauplius::hamiltonian
