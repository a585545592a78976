// A reusable ODE integrator on SUNDIALS CVODES (Adams or BDF) with optional forward
// sensitivities (staggered, user right-hand side, inside the error control), quadratures and
// dense output. This is the only header through which SUNDIALS is used: no SUNDIALS type
// appears here (pimpl), every handle is owned by an RAII wrapper in ode_solver.cc, and
// CVODES' error messages are captured into the returned status instead of being printed.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"

namespace nauplius::hamiltonian {

enum class IntegrationMethod { kAdams, kBdf };

// Defaults for the Hamiltonian flows. rtol 1e-10 keeps shooting residuals near 1e-10 over one
// period (the shooting target) with a margin; atol 1e-12 is relative to O(1) states, so it
// only matters near zero crossings. Verification re-integrates 100× tighter.
inline constexpr double kDefaultRtol = 1e-10;
inline constexpr double kDefaultAtol = 1e-12;
// Each call may take at most this many internal steps (CVODES' default of 500 is too low for
// strongly rotating costates over long horizons, and a hang is worse than a failure status).
inline constexpr long kDefaultMaxSteps = 200000;

struct IntegratorOptions {
  double rtol = kDefaultRtol;
  double atol = kDefaultAtol;
  IntegrationMethod method = IntegrationMethod::kAdams;
  long max_steps = kDefaultMaxSteps;
  // Polled in every right-hand-side evaluation: a stopped run ends the integration with
  // Code::kStopped (deadline or cancellation, docs/guarantees.md).
  core::StopToken stop;
};

// Largest accepted max_steps (a bound on work per call, docs/guarantees.md "Limits").
inline constexpr long kMaxStepsLimit = 100000000;

// Throws core::InputError when a tolerance is not a positive finite number (or below 1e-16,
// beyond double precision) or max_steps is outside 1..kMaxStepsLimit (messages name
// --rtol/--atol/--max-steps as the CLI spells them).
void ValidateOptions(const IntegratorOptions& options);

// "adams" or "bdf" (as --method spells them); throws core::InputError for anything else.
IntegrationMethod ParseIntegrationMethod(const std::string& name);

// Outcome of one integration, with the solver's counters.
struct IntegrationStatus {
  enum class Code {
    kSuccess,
    kTooMuchWork,         // max_steps reached
    kTooMuchAccuracy,     // tolerances below what double precision allows
    kErrorTestFailure,    // repeated error-test failures (e.g. a singularity)
    kConvergenceFailure,  // nonlinear solver failed repeatedly
    kRhsFailure,          // the right-hand side reported a failure (e.g. non-finite values)
    kBadInput,            // non-finite initial values or an unusable request
    kStopped,             // the run's deadline passed or it was cancelled (StopToken)
    kSetupFailure,        // SUNDIALS could not allocate or configure its memory
    kOtherFailure,
  };
  Code code = Code::kSuccess;
  int cvodes_flag = 0;
  std::string message;
  double t_reached = 0.0;  // where the integration stopped
  long steps = 0;
  long rhs_evaluations = 0;
  long sensitivity_rhs_evaluations = 0;
  long error_test_failures = 0;
  bool ok() const { return code == Code::kSuccess; }
};

// "success", "too much work", ... (for messages and JSON).
const char* IntegrationCodeName(IntegrationStatus::Code code);

// The system dy/dt = f(t, y) an OdeSolver integrates. Return values of the callbacks: 0 ok,
// > 0 recoverable (CVODES retries with a smaller step), < 0 unrecoverable.
class OdeProblem {
 public:
  virtual ~OdeProblem() = default;
  virtual int dim() const = 0;
  virtual int Rhs(double t, const double* y, double* ydot) = 0;
  // Dense Jacobian ∂f/∂y (dim×dim, column-major), used by BDF when has_jacobian(); otherwise
  // CVODES forms difference quotients.
  virtual bool has_jacobian() const { return false; }
  virtual int Jacobian(double /*t*/, const double* /*y*/, double* /*jacobian*/) { return -1; }
  // Quadratures q' = g(t, y), integrated with error control.
  virtual int quadrature_dim() const { return 0; }
  virtual int QuadratureRhs(double /*t*/, const double* /*y*/, double* /*qdot*/) { return -1; }
  // Forward sensitivities s_j' = (∂f/∂y) s_j, j < sensitivity_count(); all at once.
  virtual int sensitivity_count() const { return 0; }
  virtual int SensitivityRhs(double /*t*/, const double* /*y*/, int /*count*/,
                             const double* const* /*s*/, double* const* /*sdot*/) {
    return -1;
  }
};

// Dense output: the observer is called with y(t) at each requested time (in the direction of
// integration, inside [t0, t1]) and, if every_step, after each internal step as well.
struct OutputRequest {
  std::vector<double> times;
  bool every_step = false;
  std::function<void(double t, const double* y)> observer;
};

class OdeSolver {
 public:
  explicit OdeSolver(const IntegratorOptions& options = {});
  ~OdeSolver();
  OdeSolver(OdeSolver&&) noexcept;
  OdeSolver& operator=(OdeSolver&&) noexcept;
  OdeSolver(const OdeSolver&) = delete;
  OdeSolver& operator=(const OdeSolver&) = delete;

  const IntegratorOptions& options() const;
  // Throws std::invalid_argument (see ValidateOptions).
  void set_options(const IntegratorOptions& options);

  // Integrates `problem` from t0 to t1 (t1 < t0 integrates backward).
  // y: problem.dim() values, y(t0) in, y(t1) out (the last value reached on failure).
  // sensitivities: dim × sensitivity_count() values, column-major, S(t0) in, S(t1) out;
  //   nullptr when the problem has none.
  // quadrature: quadrature_dim() values, out: ∫_{t0}^{t1} g; nullptr when it has none.
  // The CVODES memory is created once per problem shape and re-initialized on later calls.
  IntegrationStatus Integrate(OdeProblem& problem, double t0, double t1, double* y,
                              double* sensitivities = nullptr, double* quadrature = nullptr,
                              const OutputRequest* output = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nauplius::hamiltonian
