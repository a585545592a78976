#include "nauplius/abnormal/curve_checks.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nauplius/core/dual.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/core/lie_brackets.h"
#include "nauplius/hamiltonian/hamiltonian_ad.h"
#include "nauplius/hamiltonian/hamiltonian_values.h"
#include "nauplius/hamiltonian/ode_solver.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"

namespace nauplius::abnormal {

namespace {

const core::SwimmerModel kModel{2};
using Vector5 = Eigen::Matrix<double, 5, 1>;

// ⟨p, F1 + F2⟩ (the abnormal Hamiltonian with u1 = u2 = 1) in any scalar type.
template <typename S>
S FixedControlHamiltonian(const S* z) {
  std::array<S, 5> f1, f2;
  core::ControlField(kModel, 0, z, f1.data());
  core::ControlField(kModel, 1, z, f2.data());
  S h(0.0);
  for (int i = 0; i < 5; ++i) h += z[5 + i] * (f1[i] + f2[i]);
  return h;
}

void FixedControlVectorField(const double* z, double* f) {
  hamiltonian::HamiltonianVectorFieldByAD<10>(
      [](const auto* zd) { return FixedControlHamiltonian(zd); }, z, f);
}

// dz/dt = (F1 + F2, −∂_q⟨p, F1 + F2⟩), optionally with the costate matrix M (p = M p0 along q).
class FixedControlProblem final : public hamiltonian::OdeProblem {
 public:
  explicit FixedControlProblem(bool with_costate_matrix) : matrix_(with_costate_matrix) {}
  int dim() const override { return matrix_ ? 5 + 25 : 10; }
  int Rhs(double, const double* y, double* ydot) override {
    if (!matrix_) {
      FixedControlVectorField(y, ydot);
      return 0;
    }
    // q' = F1 + F2; M' = −Aᵀ M with A = ∂(F1 + F2)/∂q.
    using D = core::Dual<double, 5>;
    std::array<D, 5> q, f1, f2;
    for (int i = 0; i < 5; ++i) q[i] = D::Variable(y[i], i);
    core::ControlField(kModel, 0, q.data(), f1.data());
    core::ControlField(kModel, 1, q.data(), f2.data());
    Eigen::Matrix<double, 5, 5> a;
    for (int i = 0; i < 5; ++i) {
      ydot[i] = f1[i].v + f2[i].v;
      for (int j = 0; j < 5; ++j) a(i, j) = f1[i].d[j] + f2[i].d[j];
    }
    const Eigen::Map<const Eigen::Matrix<double, 5, 5>> m(y + 5);
    Eigen::Map<Eigen::Matrix<double, 5, 5>>(ydot + 5) = -a.transpose() * m;
    return 0;
  }

 private:
  bool matrix_;
};

hamiltonian::IntegratorOptions TightIntegration() {
  hamiltonian::IntegratorOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  return options;
}

std::vector<double> SampleTimes() {
  std::vector<double> times;
  for (int j = 0; j <= kCheckSamples; ++j) times.push_back(kCheckHorizon * j / kCheckSamples);
  return times;
}

// The four abnormal constraints at z (u = (1, 1)).
double ConstraintViolation(const double* q, const double* p) {
  Eigen::VectorXd qv = Eigen::Map<const Eigen::VectorXd>(q, 5);
  const Eigen::Matrix<double, 5, 10> f = core::PaperFields(kModel, qv);
  const Eigen::Map<const Vector5> pv(p);
  return std::max({std::abs(pv.dot(f.col(0))), std::abs(pv.dot(f.col(1))),
                   std::abs(pv.dot(f.col(2))), std::abs(pv.dot(f.col(3) + f.col(4)))});
}

// Least-squares circle through the points (Kåsa fit) and the angular rate about its centre.
void FitCircle(const std::vector<double>& t, const std::vector<Eigen::Vector2d>& xy, double& radius,
               double& rate) {
  const int n = static_cast<int>(xy.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a.row(i) << xy[i].x(), xy[i].y(), 1.0;
    b[i] = -(xy[i].squaredNorm());
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d centre(-s[0] / 2, -s[1] / 2);
  radius = std::sqrt(centre.squaredNorm() - s[2]);
  // Unwrapped angle, then its least-squares slope.
  std::vector<double> angle(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d d = xy[i] - centre;
    angle[i] = std::atan2(d.y(), d.x());
    if (i > 0) {
      while (angle[i] - angle[i - 1] > std::numbers::pi) angle[i] -= 2 * std::numbers::pi;
      while (angle[i] - angle[i - 1] < -std::numbers::pi) angle[i] += 2 * std::numbers::pi;
    }
  }
  double mt = 0.0, ma = 0.0;
  for (int i = 0; i < n; ++i) mt += t[i] / n, ma += angle[i] / n;
  double num = 0.0, den = 0.0;
  for (int i = 0; i < n; ++i) {
    num += (t[i] - mt) * (angle[i] - ma);
    den += (t[i] - mt) * (t[i] - mt);
  }
  rate = num / den;
}

}  // namespace

bool CurveChecks::holds() const {
  return horizontality <= kExactTolerance && costate <= kExactTolerance &&
         constraints <= kExactTolerance && integration <= kIntegrationTolerance &&
         radius <= kIntegrationTolerance && rate <= kIntegrationTolerance;
}

CurveFunction ClosedForm(CurveFamily family, CostateFormula formula, const CurveParameters& a) {
  return [family, formula, a](double t, double* q, double* p, double* dq, double* dp) {
    using D = core::Dual<double, 1>;
    std::array<D, 5> qd, pd;
    EvaluateCurve(family, formula, a, D::Variable(t, 0), qd.data(), pd.data());
    for (int i = 0; i < 5; ++i) {
      q[i] = qd[i].v;
      p[i] = pd[i].v;
      if (dq) dq[i] = qd[i].d[0];
      if (dp) dp[i] = pd[i].d[0];
    }
  };
}

CurveChecks CheckCurve(const CurveFunction& curve, double printed_radius, double printed_rate) {
  CurveChecks checks;
  const std::vector<double> times = SampleTimes();
  double z0[10];
  for (double t : times) {
    double z[10], dq[5], dp[5], f[10];
    curve(t, z, z + 5, dq, dp);
    if (t == 0.0) std::copy(z, z + 10, z0);
    FixedControlVectorField(z, f);  // (F1 + F2, −∂_q⟨p, F1 + F2⟩)
    for (int i = 0; i < 5; ++i) {
      checks.horizontality = std::max(checks.horizontality, std::abs(dq[i] - f[i]));
      checks.costate = std::max(checks.costate, std::abs(dp[i] - f[5 + i]));
    }
    checks.constraints = std::max(checks.constraints, ConstraintViolation(z, z + 5));
  }
  // Independent integration from the closed form's initial point.
  FixedControlProblem problem(false);
  hamiltonian::OdeSolver solver(TightIntegration());
  std::vector<Eigen::Vector2d> xy;
  hamiltonian::OutputRequest output;
  output.times = times;
  output.observer = [&](double t, const double* y) {
    double z[10];
    curve(t, z, z + 5, nullptr, nullptr);
    for (int i = 0; i < 10; ++i)
      checks.integration = std::max(checks.integration, std::abs(y[i] - z[i]));
    xy.emplace_back(y[0], y[1]);
  };
  double y[10];
  std::copy(z0, z0 + 10, y);
  const hamiltonian::IntegrationStatus status =
      solver.Integrate(problem, 0.0, kCheckHorizon, y, nullptr, nullptr, &output);
  if (!status.ok())
    throw std::runtime_error("abnormal curve integration failed: " + status.message);
  FitCircle(times, xy, checks.fitted_radius, checks.fitted_rate);
  checks.radius = std::abs(checks.fitted_radius - printed_radius);
  checks.rate = std::abs(checks.fitted_rate - printed_rate);
  return checks;
}

CovectorSpace AbnormalCovectorSpace(const CurveFunction& curve,
                                    const std::vector<CurveFunction>& family_members) {
  const std::vector<double> times = SampleTimes();
  double z0[10];
  curve(0.0, z0, z0 + 5, nullptr, nullptr);
  // Rows: the four constraints at each sample, as linear forms in p(0).
  Eigen::MatrixXd rows(4 * static_cast<Eigen::Index>(times.size()), 5);
  int r = 0;
  FixedControlProblem problem(true);
  hamiltonian::OdeSolver solver(TightIntegration());
  hamiltonian::OutputRequest output;
  output.times = times;
  output.observer = [&](double, const double* y) {
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(y, 5);
    const Eigen::Map<const Eigen::Matrix<double, 5, 5>> m(y + 5);
    const Eigen::Matrix<double, 5, 10> f = core::PaperFields(kModel, q);
    rows.row(r++) = f.col(0).transpose() * m;
    rows.row(r++) = f.col(1).transpose() * m;
    rows.row(r++) = f.col(2).transpose() * m;
    rows.row(r++) = (f.col(3) + f.col(4)).transpose() * m;
  };
  double y[30];
  std::copy(z0, z0 + 5, y);
  Eigen::Map<Eigen::Matrix<double, 5, 5>>(y + 5).setIdentity();
  const hamiltonian::IntegrationStatus status =
      solver.Integrate(problem, 0.0, kCheckHorizon, y, nullptr, nullptr, &output);
  if (!status.ok())
    throw std::runtime_error("costate matrix integration failed: " + status.message);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rows.topRows(r), Eigen::ComputeFullV);
  const Eigen::VectorXd sigma = svd.singularValues();
  const int rank = core::NumericalRank(sigma);
  CovectorSpace space;
  space.dimension = 5 - rank;
  // Members of the formula family that are valid covectors, and the dimension they span.
  Eigen::MatrixXd members(5, 0);
  for (const auto& member : family_members) {
    double z[10];
    member(0.0, z, z + 5, nullptr, nullptr);
    const Eigen::Map<const Vector5> p(z + 5);
    if ((rows.topRows(r) * p).cwiseAbs().maxCoeff() > 1e-8 * std::max(1.0, p.norm())) continue;
    members.conservativeResize(5, members.cols() + 1);
    members.col(members.cols() - 1) = p;
  }
  if (members.cols() > 0) {
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(members).singularValues();
    for (Eigen::Index i = 0; i < s.size(); ++i) space.spanned_by_formula += s[i] > 1e-8 * s[0];
  }
  return space;
}

double SingularStrokeNetMotion() {
  double worst = 0.0;
  const double s1 = 2.0 * std::atan(2.0);
  for (double psi : {0.0, s1, -s1}) {
    // θ1 goes 1.0 → 2.2 → 1.3 → 3.0 → 1.0 along the line θ2 = θ1 − ψ (+2π to sit in the box).
    hamiltonian::LegPath path;
    const double stops[] = {1.0, 2.2, 1.3, 3.0, 1.0};
    path.times.resize(5);
    path.angles.resize(5, 2);
    for (int k = 0; k < 5; ++k) {
      path.times[k] = 1.1 * k;
      path.angles.row(k) << stops[k], stops[k] - psi + (psi <= 0.0 ? 0.0 : 2 * std::numbers::pi);
    }
    const hamiltonian::StrokeResult result = hamiltonian::SimulateStroke(
        kModel, path, Eigen::Vector3d(0.2, -0.3, 0.4), TightIntegration());
    if (!result.status.ok()) throw std::runtime_error("singular stroke integration failed");
    worst = std::max(
        {worst, std::abs(result.net_rotation), result.net_displacement.cwiseAbs().maxCoeff()});
  }
  return worst;
}

}  // namespace nauplius::abnormal
