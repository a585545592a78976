#include "nauplius/hamiltonian/ode_solver.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/sundials_compat_internal.h"

namespace nauplius::hamiltonian {

namespace {

// RAII owners of SUNDIALS handles.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct NonlinearSolverDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;
using NonlinearSolverPtr = std::unique_ptr<_generic_SUNNonlinearSolver, NonlinearSolverDeleter>;
using MatrixPtr = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<_generic_SUNLinearSolver, LinearSolverDeleter>;

// An array of sensitivity vectors.
class VectorArray {
 public:
  VectorArray() = default;
  VectorArray(int count, N_Vector like) : count_(count), v_(N_VCloneVectorArray(count, like)) {}
  ~VectorArray() {
    if (v_) N_VDestroyVectorArray(v_, count_);
  }
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  VectorArray& operator=(VectorArray&& other) noexcept {
    std::swap(count_, other.count_);
    std::swap(v_, other.v_);
    return *this;
  }
  N_Vector* get() const { return v_; }

 private:
  int count_ = 0;
  N_Vector* v_ = nullptr;
};

bool AllFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  return true;
}

// Faster versions of the serial N_Vector operations CVODES spends most of its time in for our
// 74–110-dimensional augmented flows (measured with perf: the weighted RMS norm and linear
// sums took ~40 % of an integration). Debian's build evaluates the norm as one serial
// dependency chain; four partial sums let the CPU pipeline it. Same arithmetic otherwise
// (only the summation order of the norm differs, at the rounding level).
double WeightedSquareSum(const double* x, const double* w, sunindextype n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4) {
    const double a = x[i] * w[i], b = x[i + 1] * w[i + 1], c = x[i + 2] * w[i + 2],
                 d = x[i + 3] * w[i + 3];
    s0 += a * a;
    s1 += b * b;
    s2 += c * c;
    s3 += d * d;
  }
  for (; i < n; ++i) s0 += (x[i] * w[i]) * (x[i] * w[i]);
  return (s0 + s1) + (s2 + s3);
}
sunrealtype FastWrmsNorm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  return std::sqrt(WeightedSquareSum(NV_DATA_S(x), NV_DATA_S(w), n) / double(n));
}
void FastLinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void FastScale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

// Installs the operations above in v's table; clones (all of CVODES' work vectors) copy it.
void InstallFastOperations(N_Vector v) {
  v->ops->nvwrmsnorm = FastWrmsNorm;
  v->ops->nvlinearsum = FastLinearSum;
  v->ops->nvscale = FastScale;
}

}  // namespace

IntegrationMethod ParseIntegrationMethod(const std::string& name) {
  if (name == "adams") return IntegrationMethod::kAdams;
  if (name == "bdf") return IntegrationMethod::kBdf;
  throw core::InputError("--method must be 'adams' or 'bdf', got '" + name + "'");
}

void ValidateOptions(const IntegratorOptions& options) {
  // Below ~1e-16 relative, CVODES can only report "too much accuracy requested".
  constexpr double kFinestTolerance = 1e-16;
  if (!(options.rtol >= kFinestTolerance) || !std::isfinite(options.rtol) || options.rtol > 1.0) {
    throw core::InputError("--rtol must be a number in [1e-16, 1]");
  }
  if (!(options.atol > 0.0) || !std::isfinite(options.atol) || options.atol > 1.0) {
    throw core::InputError("--atol must be a number in (0, 1]");
  }
  if (options.max_steps < 1 || options.max_steps > kMaxStepsLimit) {
    throw core::InputError("--max-steps must be between 1 and " + std::to_string(kMaxStepsLimit));
  }
}

const char* IntegrationCodeName(IntegrationStatus::Code code) {
  using Code = IntegrationStatus::Code;
  switch (code) {
    case Code::kSuccess:
      return "success";
    case Code::kTooMuchWork:
      return "too much work";
    case Code::kTooMuchAccuracy:
      return "too much accuracy requested";
    case Code::kErrorTestFailure:
      return "error test failures";
    case Code::kConvergenceFailure:
      return "convergence failures";
    case Code::kRhsFailure:
      return "right-hand side failure";
    case Code::kBadInput:
      return "bad input";
    case Code::kStopped:
      return "stopped";
    case Code::kSetupFailure:
      return "setup failure";
    case Code::kOtherFailure:
      break;
  }
  return "other failure";
}

struct OdeSolver::Impl {
  // Shape of the configured CVODES memory; a different shape rebuilds it.
  struct Shape {
    int dim = -1, quadratures = 0, sensitivities = 0;
    IntegrationMethod method = IntegrationMethod::kAdams;
    bool jacobian = false;
    bool operator==(const Shape&) const = default;
  };

  IntegratorOptions options;
  Shape shape;
  bool built = false;
  OdeProblem* problem = nullptr;
  std::string last_error;
  std::vector<const double*> s_in;
  std::vector<double*> s_out;

  // Declaration order = reverse destruction order: CVODES memory goes first.
  ContextPtr context;
  VectorPtr y, quadrature, scratch;
  VectorArray sensitivities;
  MatrixPtr matrix;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr nonlinear_solver, sensitivity_solver;
  CvodePtr cvode;

  static int RhsTrampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    if (self->options.stop.stop_requested()) {
      self->last_error = std::string("stopped at t = ") + std::to_string(t) + " (" +
                         self->options.stop.reason() + ")";
      return -1;
    }
    const int n = self->shape.dim;
    const int flag = self->problem->Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    if (flag != 0) return flag;
    // Non-finite derivatives: let CVODES retry with a smaller step, then fail cleanly.
    return AllFinite(N_VGetArrayPointer(ydot), n) ? 0 : 1;
  }
  static int QuadratureTrampoline(sunrealtype t, N_Vector y, N_Vector qdot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->problem->QuadratureRhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(qdot));
  }
  static int SensitivityTrampoline(int count, sunrealtype t, N_Vector y, N_Vector /*ydot*/,
                                   N_Vector* s, N_Vector* sdot, void* data, N_Vector /*tmp1*/,
                                   N_Vector /*tmp2*/) {
    auto* self = static_cast<Impl*>(data);
    for (int j = 0; j < count; ++j) {
      self->s_in[j] = N_VGetArrayPointer(s[j]);
      self->s_out[j] = N_VGetArrayPointer(sdot[j]);
    }
    return self->problem->SensitivityRhs(t, N_VGetArrayPointer(y), count, self->s_in.data(),
                                         self->s_out.data());
  }
  static int JacobianTrampoline(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jacobian,
                                void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    // SUNDenseMatrix storage is column-major with leading dimension = rows.
    return self->problem->Jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Data(jacobian));
  }

  // A failed SUNDIALS setup call: the status says which one.
  static IntegrationStatus SetupFailure(const std::string& call, int flag) {
    IntegrationStatus status;
    status.code = IntegrationStatus::Code::kSetupFailure;
    status.cvodes_flag = flag;
    status.message = call + " failed (flag " + std::to_string(flag) + ")";
    return status;
  }

  void Release() {
    built = false;
    cvode.reset();
    sensitivity_solver.reset();
    nonlinear_solver.reset();
    linear_solver.reset();
    matrix.reset();
    sensitivities = VectorArray();
    quadrature.reset();
  }

  // Builds CVODES memory for `wanted`, initialized at (t0, y0, s0).
  IntegrationStatus Build(const Shape& wanted, double t0, const double* y0, const double* s0) {
    Release();
    SUNContext ctx = context.get();
    shape = wanted;
    y.reset(N_VNew_Serial(wanted.dim, ctx));
    scratch.reset(N_VNew_Serial(wanted.dim, ctx));
    if (!y || !scratch) return SetupFailure("N_VNew_Serial", 0);
    std::memcpy(N_VGetArrayPointer(y.get()), y0, sizeof(double) * wanted.dim);
    InstallFastOperations(y.get());
    cvode.reset(CVodeCreate(wanted.method == IntegrationMethod::kAdams ? CV_ADAMS : CV_BDF, ctx));
    if (!cvode) return SetupFailure("CVodeCreate", 0);
    void* mem = cvode.get();
    if (int f = internal::CaptureErrors(ctx, mem, &last_error); f != 0) {
      return SetupFailure("installing the CVODES error handler", f);
    }
    if (int f = CVodeInit(mem, RhsTrampoline, t0, y.get()); f != CV_SUCCESS) {
      return SetupFailure("CVodeInit", f);
    }
    if (int f = CVodeSetUserData(mem, this); f != CV_SUCCESS) {
      return SetupFailure("CVodeSetUserData", f);
    }
    IntegrationStatus status = BuildNonlinearSolver(wanted);
    if (status.ok() && wanted.quadratures > 0) status = BuildQuadratures(wanted);
    if (status.ok() && wanted.sensitivities > 0) status = BuildSensitivities(wanted, s0);
    built = status.ok();
    return status;
  }

  IntegrationStatus BuildNonlinearSolver(const Shape& wanted) {
    SUNContext ctx = context.get();
    void* mem = cvode.get();
    if (wanted.method == IntegrationMethod::kAdams) {
      // Non-stiff: fixed-point iteration needs no Jacobian or linear solve.
      nonlinear_solver.reset(SUNNonlinSol_FixedPoint(y.get(), 0, ctx));
      if (!nonlinear_solver) return SetupFailure("SUNNonlinSol_FixedPoint", 0);
      if (int f = CVodeSetNonlinearSolver(mem, nonlinear_solver.get()); f != CV_SUCCESS) {
        return SetupFailure("CVodeSetNonlinearSolver", f);
      }
      return {};
    }
    matrix.reset(SUNDenseMatrix(wanted.dim, wanted.dim, ctx));
    if (!matrix) return SetupFailure("SUNDenseMatrix", 0);
    linear_solver.reset(SUNLinSol_Dense(y.get(), matrix.get(), ctx));
    if (!linear_solver) return SetupFailure("SUNLinSol_Dense", 0);
    if (int f = CVodeSetLinearSolver(mem, linear_solver.get(), matrix.get()); f != CV_SUCCESS) {
      return SetupFailure("CVodeSetLinearSolver", f);
    }
    if (wanted.jacobian) {
      if (int f = CVodeSetJacFn(mem, JacobianTrampoline); f != CV_SUCCESS) {
        return SetupFailure("CVodeSetJacFn", f);
      }
    }
    return {};
  }

  IntegrationStatus BuildQuadratures(const Shape& wanted) {
    quadrature.reset(N_VNew_Serial(wanted.quadratures, context.get()));
    if (!quadrature) return SetupFailure("N_VNew_Serial", 0);
    N_VConst(0.0, quadrature.get());
    if (int f = CVodeQuadInit(cvode.get(), QuadratureTrampoline, quadrature.get());
        f != CV_SUCCESS) {
      return SetupFailure("CVodeQuadInit", f);
    }
    if (int f = CVodeSetQuadErrCon(cvode.get(), SUNTRUE); f != CV_SUCCESS) {
      return SetupFailure("CVodeSetQuadErrCon", f);
    }
    return {};
  }

  IntegrationStatus BuildSensitivities(const Shape& wanted, const double* s0) {
    void* mem = cvode.get();
    sensitivities = VectorArray(wanted.sensitivities, y.get());
    if (!sensitivities.get()) return SetupFailure("N_VCloneVectorArray", 0);
    LoadSensitivities(s0);
    if (int f = CVodeSensInit(mem, wanted.sensitivities, CV_STAGGERED, SensitivityTrampoline,
                              sensitivities.get());
        f != CV_SUCCESS) {
      return SetupFailure("CVodeSensInit", f);
    }
    if (int f = CVodeSensEEtolerances(mem); f != CV_SUCCESS) {
      return SetupFailure("CVodeSensEEtolerances", f);
    }
    if (int f = CVodeSetSensErrCon(mem, SUNTRUE); f != CV_SUCCESS) {
      return SetupFailure("CVodeSetSensErrCon", f);
    }
    if (wanted.method == IntegrationMethod::kAdams) {
      sensitivity_solver.reset(
          SUNNonlinSol_FixedPointSens(wanted.sensitivities, y.get(), 0, context.get()));
      if (!sensitivity_solver) return SetupFailure("SUNNonlinSol_FixedPointSens", 0);
      if (int f = CVodeSetNonlinearSolverSensStg(mem, sensitivity_solver.get()); f != CV_SUCCESS) {
        return SetupFailure("CVodeSetNonlinearSolverSensStg", f);
      }
    }
    s_in.assign(wanted.sensitivities, nullptr);
    s_out.assign(wanted.sensitivities, nullptr);
    return {};
  }

  void LoadSensitivities(const double* s0) {
    for (int j = 0; j < shape.sensitivities; ++j) {
      std::memcpy(N_VGetArrayPointer(sensitivities.get()[j]), s0 + std::size_t(j) * shape.dim,
                  sizeof(double) * shape.dim);
    }
  }

  // Re-initializes existing memory of the same shape at (t0, y0, s0).
  IntegrationStatus Reinitialize(double t0, const double* y0, const double* s0) {
    void* mem = cvode.get();
    std::memcpy(N_VGetArrayPointer(y.get()), y0, sizeof(double) * shape.dim);
    if (int f = CVodeReInit(mem, t0, y.get()); f != CV_SUCCESS)
      return SetupFailure("CVodeReInit", f);
    if (shape.quadratures > 0) {
      N_VConst(0.0, quadrature.get());
      if (int f = CVodeQuadReInit(mem, quadrature.get()); f != CV_SUCCESS) {
        return SetupFailure("CVodeQuadReInit", f);
      }
    }
    if (shape.sensitivities > 0) {
      LoadSensitivities(s0);
      if (int f = CVodeSensReInit(mem, CV_STAGGERED, sensitivities.get()); f != CV_SUCCESS) {
        return SetupFailure("CVodeSensReInit", f);
      }
    }
    return {};
  }

  // Tolerances, step limit and stop time of one run.
  IntegrationStatus Configure(double t1) {
    void* mem = cvode.get();
    if (int f = CVodeSStolerances(mem, options.rtol, options.atol); f != CV_SUCCESS) {
      return SetupFailure("CVodeSStolerances", f);
    }
    if (shape.quadratures > 0) {
      if (int f = CVodeQuadSStolerances(mem, options.rtol, options.atol); f != CV_SUCCESS) {
        return SetupFailure("CVodeQuadSStolerances", f);
      }
    }
    if (int f = CVodeSetMaxNumSteps(mem, options.max_steps); f != CV_SUCCESS) {
      return SetupFailure("CVodeSetMaxNumSteps", f);
    }
    if (int f = CVodeSetStopTime(mem, t1); f != CV_SUCCESS)
      return SetupFailure("CVodeSetStopTime", f);
    return {};
  }

  // Steps one at a time to t1, calling the observer at the requested times (each found by a
  // forward scan of the sorted list: linear in the number of requests) and after every step.
  int AdvanceWithOutput(double t0, double t1, const double* y0, const OutputRequest& output,
                        sunrealtype& t) {
    void* mem = cvode.get();
    const double direction = t1 > t0 ? 1.0 : -1.0;
    const auto emit = [&](double time, const double* values) {
      if (output.observer) output.observer(time, values);
    };
    std::size_t next = 0;
    while (next < output.times.size() && direction * (output.times[next] - t0) <= 0.0) {
      if (output.times[next] == t0) emit(t0, y0);
      ++next;
    }
    double* interpolated = N_VGetArrayPointer(scratch.get());
    for (;;) {
      int flag = CVode(mem, t1, y.get(), &t, CV_ONE_STEP);
      if (flag < 0) return flag;
      while (next < output.times.size() && direction * (output.times[next] - t) <= 0.0) {
        if (direction * (output.times[next] - t1) > 0.0) {
          next = output.times.size();
          break;
        }
        if (int f = CVodeGetDky(mem, output.times[next], 0, scratch.get()); f != CV_SUCCESS) {
          return f;
        }
        emit(output.times[next], interpolated);
        ++next;
      }
      if (output.every_step) emit(t, N_VGetArrayPointer(y.get()));
      if (flag == CV_TSTOP_RETURN || t == t1) return flag;
      // In one-step mode CVODES' step limit applies per call; enforce it over the whole run.
      long steps = 0;
      CVodeGetNumSteps(mem, &steps);
      if (steps >= options.max_steps) {
        last_error = "at t = " + std::to_string(t) +
                     ", max_steps = " + std::to_string(options.max_steps) +
                     " taken before reaching tout";
        return CV_TOO_MUCH_WORK;
      }
    }
  }

  // Counters, the final state, and sensitivities/quadratures on success.
  void Collect(int flag, sunrealtype t, int n, double* out, double* s, double* q,
               IntegrationStatus& status) {
    void* mem = cvode.get();
    status.t_reached = t;
    CVodeGetNumSteps(mem, &status.steps);
    CVodeGetNumRhsEvals(mem, &status.rhs_evaluations);
    CVodeGetNumErrTestFails(mem, &status.error_test_failures);
    if (shape.sensitivities > 0) CVodeGetSensNumRhsEvals(mem, &status.sensitivity_rhs_evaluations);
    std::memcpy(out, N_VGetArrayPointer(y.get()), sizeof(double) * n);
    if (flag < 0) {
      status.code =
          options.stop.stop_requested() ? IntegrationStatus::Code::kStopped : CodeOfFlag(flag);
      status.cvodes_flag = flag;
      status.message = last_error.empty() ? std::string(CVodeGetReturnFlagName(flag)) : last_error;
      return;
    }
    if (shape.sensitivities > 0 && CVodeGetSens(mem, &t, sensitivities.get()) == CV_SUCCESS) {
      for (int j = 0; j < shape.sensitivities; ++j) {
        std::memcpy(s + std::size_t(j) * n, N_VGetArrayPointer(sensitivities.get()[j]),
                    sizeof(double) * n);
      }
    }
    if (shape.quadratures > 0 && CVodeGetQuad(mem, &t, quadrature.get()) == CV_SUCCESS && q) {
      std::memcpy(q, N_VGetArrayPointer(quadrature.get()), sizeof(double) * shape.quadratures);
    }
  }

  static IntegrationStatus::Code CodeOfFlag(int flag);
};

OdeSolver::OdeSolver(const IntegratorOptions& options) : impl_(std::make_unique<Impl>()) {
  set_options(options);
  SUNContext ctx = nullptr;
  if (internal::CreateContext(&ctx) != 0) throw core::NumericalError("SUNContext_Create failed");
  impl_->context.reset(ctx);
}

OdeSolver::~OdeSolver() = default;
OdeSolver::OdeSolver(OdeSolver&&) noexcept = default;
OdeSolver& OdeSolver::operator=(OdeSolver&&) noexcept = default;

const IntegratorOptions& OdeSolver::options() const { return impl_->options; }

void OdeSolver::set_options(const IntegratorOptions& options) {
  ValidateOptions(options);
  impl_->options = options;
}

IntegrationStatus::Code OdeSolver::Impl::CodeOfFlag(int flag) {
  using Code = IntegrationStatus::Code;
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return Code::kTooMuchWork;
    case CV_TOO_MUCH_ACC:
      return Code::kTooMuchAccuracy;
    case CV_ERR_FAILURE:
      return Code::kErrorTestFailure;
    case CV_CONV_FAILURE:
      return Code::kConvergenceFailure;
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
    case CV_SRHSFUNC_FAIL:
    case CV_FIRST_SRHSFUNC_ERR:
    case CV_REPTD_SRHSFUNC_ERR:
    case CV_UNREC_SRHSFUNC_ERR:
    case CV_QRHSFUNC_FAIL:
    case CV_FIRST_QRHSFUNC_ERR:
    case CV_REPTD_QRHSFUNC_ERR:
    case CV_UNREC_QRHSFUNC_ERR:
      return Code::kRhsFailure;
    case CV_ILL_INPUT:
    case CV_TOO_CLOSE:
      return Code::kBadInput;
    default:
      return Code::kOtherFailure;
  }
}

IntegrationStatus OdeSolver::Integrate(OdeProblem& problem, double t0, double t1, double* y,
                                       double* sensitivities, double* quadrature,
                                       const OutputRequest* output) {
  Impl& s = *impl_;
  IntegrationStatus status;
  status.t_reached = t0;
  const int n = problem.dim();
  const Impl::Shape wanted{n, problem.quadrature_dim(),
                           sensitivities ? problem.sensitivity_count() : 0, s.options.method,
                           s.options.method == IntegrationMethod::kBdf && problem.has_jacobian()};
  if (!AllFinite(y, n) || !std::isfinite(t0) || !std::isfinite(t1) ||
      (sensitivities && !AllFinite(sensitivities, n * wanted.sensitivities))) {
    status.code = IntegrationStatus::Code::kBadInput;
    status.message = "initial values or times are not finite";
    return status;
  }
  if (wanted.quadratures > 0 && quadrature) {
    for (int k = 0; k < wanted.quadratures; ++k) quadrature[k] = 0.0;
  }
  if (t1 == t0) {
    if (output && output->observer) {
      for (double t : output->times) {
        if (t == t0) output->observer(t, y);
      }
    }
    return status;
  }
  s.problem = &problem;
  s.last_error.clear();
  status = (wanted == s.shape && s.built) ? s.Reinitialize(t0, y, sensitivities)
                                          : s.Build(wanted, t0, y, sensitivities);
  if (status.ok()) status = s.Configure(t1);
  if (!status.ok()) {
    s.Release();  // never reuse half-configured memory
    return status;
  }
  sunrealtype t = t0;
  const int flag = output ? s.AdvanceWithOutput(t0, t1, y, *output, t)
                          : CVode(s.cvode.get(), t1, s.y.get(), &t, CV_NORMAL);
  s.Collect(flag, t, n, y, sensitivities, quadrature, status);
  return status;
}

}  // namespace nauplius::hamiltonian
