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
realtype FastWrmsNorm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  return std::sqrt(WeightedSquareSum(NV_DATA_S(x), NV_DATA_S(w), n) / double(n));
}
void FastLinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void FastScale(realtype c, N_Vector x, N_Vector z) {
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

void ValidateOptions(const IntegratorOptions& options) {
  if (!(options.rtol > 0.0) || !std::isfinite(options.rtol)) {
    throw std::invalid_argument("--rtol must be a positive number");
  }
  if (!(options.atol > 0.0) || !std::isfinite(options.atol)) {
    throw std::invalid_argument("--atol must be a positive number");
  }
  if (options.max_steps < 1) throw std::invalid_argument("--max-steps must be at least 1");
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

  static int RhsTrampoline(realtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const int n = self->shape.dim;
    const int flag = self->problem->Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    if (flag != 0) return flag;
    // Non-finite derivatives: let CVODES retry with a smaller step, then fail cleanly.
    return AllFinite(N_VGetArrayPointer(ydot), n) ? 0 : 1;
  }
  static int QuadratureTrampoline(realtype t, N_Vector y, N_Vector qdot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->problem->QuadratureRhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(qdot));
  }
  static int SensitivityTrampoline(int count, realtype t, N_Vector y, N_Vector /*ydot*/,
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
  static int JacobianTrampoline(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jacobian,
                                void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    // SUNDenseMatrix storage is column-major with leading dimension = rows.
    return self->problem->Jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Data(jacobian));
  }
  static void ErrorTrampoline(int /*code*/, const char* module, const char* function, char* msg,
                              void* data) {
    auto* self = static_cast<Impl*>(data);
    self->last_error = std::string(module) + "/" + function + ": " + msg;
  }

  // Builds CVODES memory for `wanted`, initialized at (t0, y0, s0).
  void Build(const Shape& wanted, double t0, const double* y0, const double* s0) {
    cvode.reset();
    sensitivity_solver.reset();
    nonlinear_solver.reset();
    linear_solver.reset();
    matrix.reset();
    sensitivities = VectorArray();
    quadrature.reset();
    SUNContext ctx = context.get();
    shape = wanted;
    y.reset(N_VNew_Serial(wanted.dim, ctx));
    scratch.reset(N_VNew_Serial(wanted.dim, ctx));
    std::memcpy(N_VGetArrayPointer(y.get()), y0, sizeof(double) * wanted.dim);
    InstallFastOperations(y.get());
    cvode.reset(CVodeCreate(wanted.method == IntegrationMethod::kAdams ? CV_ADAMS : CV_BDF, ctx));
    if (!cvode) throw std::runtime_error("CVodeCreate failed");
    void* mem = cvode.get();
    CVodeSetErrHandlerFn(mem, ErrorTrampoline, this);
    CVodeInit(mem, RhsTrampoline, t0, y.get());
    CVodeSetUserData(mem, this);
    if (wanted.method == IntegrationMethod::kAdams) {
      // Non-stiff: fixed-point iteration needs no Jacobian or linear solve.
      nonlinear_solver.reset(SUNNonlinSol_FixedPoint(y.get(), 0, ctx));
      CVodeSetNonlinearSolver(mem, nonlinear_solver.get());
    } else {
      matrix.reset(SUNDenseMatrix(wanted.dim, wanted.dim, ctx));
      linear_solver.reset(SUNLinSol_Dense(y.get(), matrix.get(), ctx));
      CVodeSetLinearSolver(mem, linear_solver.get(), matrix.get());
      if (wanted.jacobian) CVodeSetJacFn(mem, JacobianTrampoline);
    }
    if (wanted.quadratures > 0) {
      quadrature.reset(N_VNew_Serial(wanted.quadratures, ctx));
      N_VConst(0.0, quadrature.get());
      CVodeQuadInit(mem, QuadratureTrampoline, quadrature.get());
      CVodeSetQuadErrCon(mem, SUNTRUE);
    }
    if (wanted.sensitivities > 0) {
      sensitivities = VectorArray(wanted.sensitivities, y.get());
      LoadSensitivities(s0);
      CVodeSensInit(mem, wanted.sensitivities, CV_STAGGERED, SensitivityTrampoline,
                    sensitivities.get());
      CVodeSensEEtolerances(mem);
      CVodeSetSensErrCon(mem, SUNTRUE);
      if (wanted.method == IntegrationMethod::kAdams) {
        sensitivity_solver.reset(
            SUNNonlinSol_FixedPointSens(wanted.sensitivities, y.get(), 0, ctx));
        CVodeSetNonlinearSolverSensStg(mem, sensitivity_solver.get());
      }
      s_in.assign(wanted.sensitivities, nullptr);
      s_out.assign(wanted.sensitivities, nullptr);
    }
  }

  void LoadSensitivities(const double* s0) {
    for (int j = 0; j < shape.sensitivities; ++j) {
      std::memcpy(N_VGetArrayPointer(sensitivities.get()[j]), s0 + std::size_t(j) * shape.dim,
                  sizeof(double) * shape.dim);
    }
  }
};

OdeSolver::OdeSolver(const IntegratorOptions& options) : impl_(std::make_unique<Impl>()) {
  set_options(options);
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  impl_->context.reset(ctx);
  impl_->y.reset(N_VNew_Serial(1, ctx));
}

OdeSolver::~OdeSolver() = default;
OdeSolver::OdeSolver(OdeSolver&&) noexcept = default;
OdeSolver& OdeSolver::operator=(OdeSolver&&) noexcept = default;

const IntegratorOptions& OdeSolver::options() const { return impl_->options; }

void OdeSolver::set_options(const IntegratorOptions& options) {
  ValidateOptions(options);
  impl_->options = options;
}

namespace {

IntegrationStatus::Code CodeOfFlag(int flag) {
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

}  // namespace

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
  const auto emit = [&](double t, const double* values) {
    if (output && output->observer) output->observer(t, values);
  };
  if (t1 == t0) {
    if (output) {
      for (double t : output->times) {
        if (t == t0) emit(t, y);
      }
    }
    return status;
  }
  s.problem = &problem;
  s.last_error.clear();
  if (!(wanted == s.shape) || !s.cvode) {
    s.Build(wanted, t0, y, sensitivities);
  } else {
    std::memcpy(N_VGetArrayPointer(s.y.get()), y, sizeof(double) * n);
    CVodeReInit(s.cvode.get(), t0, s.y.get());
    if (wanted.quadratures > 0) {
      N_VConst(0.0, s.quadrature.get());
      CVodeQuadReInit(s.cvode.get(), s.quadrature.get());
    }
    if (wanted.sensitivities > 0) {
      s.LoadSensitivities(sensitivities);
      CVodeSensReInit(s.cvode.get(), CV_STAGGERED, s.sensitivities.get());
    }
  }
  void* mem = s.cvode.get();
  CVodeSStolerances(mem, s.options.rtol, s.options.atol);
  if (wanted.quadratures > 0) CVodeQuadSStolerances(mem, s.options.rtol, s.options.atol);
  CVodeSetMaxNumSteps(mem, s.options.max_steps);
  CVodeSetStopTime(mem, t1);

  const double direction = t1 > t0 ? 1.0 : -1.0;
  realtype t = t0;
  int flag = 0;
  if (!output) {
    flag = CVode(mem, t1, s.y.get(), &t, CV_NORMAL);
  } else {
    std::size_t next = 0;
    while (next < output->times.size() && direction * (output->times[next] - t0) <= 0.0) {
      if (output->times[next] == t0) emit(t0, y);
      ++next;
    }
    double* interpolated = N_VGetArrayPointer(s.scratch.get());
    for (;;) {
      flag = CVode(mem, t1, s.y.get(), &t, CV_ONE_STEP);
      if (flag < 0) break;
      while (next < output->times.size() && direction * (output->times[next] - t) <= 0.0) {
        if (direction * (output->times[next] - t1) > 0.0) {
          next = output->times.size();
          break;
        }
        CVodeGetDky(mem, output->times[next], 0, s.scratch.get());
        emit(output->times[next], interpolated);
        ++next;
      }
      if (output->every_step) emit(t, N_VGetArrayPointer(s.y.get()));
      if (flag == CV_TSTOP_RETURN || t == t1) break;
      // In one-step mode CVODES' step limit applies per call; enforce it over the whole run.
      long steps = 0;
      CVodeGetNumSteps(mem, &steps);
      if (steps >= s.options.max_steps) {
        flag = CV_TOO_MUCH_WORK;
        s.last_error = "at t = " + std::to_string(t) +
                       ", max_steps = " + std::to_string(s.options.max_steps) +
                       " taken before reaching tout";
        break;
      }
    }
  }
  status.t_reached = t;
  CVodeGetNumSteps(mem, &status.steps);
  CVodeGetNumRhsEvals(mem, &status.rhs_evaluations);
  CVodeGetNumErrTestFails(mem, &status.error_test_failures);
  if (wanted.sensitivities > 0) CVodeGetSensNumRhsEvals(mem, &status.sensitivity_rhs_evaluations);
  std::memcpy(y, N_VGetArrayPointer(s.y.get()), sizeof(double) * n);
  if (flag < 0) {
    status.code = CodeOfFlag(flag);
    status.cvodes_flag = flag;
    status.message =
        s.last_error.empty() ? std::string(CVodeGetReturnFlagName(flag)) : s.last_error;
    return status;
  }
  if (wanted.sensitivities > 0) {
    CVodeGetSens(mem, &t, s.sensitivities.get());
    for (int j = 0; j < wanted.sensitivities; ++j) {
      std::memcpy(sensitivities + std::size_t(j) * n, N_VGetArrayPointer(s.sensitivities.get()[j]),
                  sizeof(double) * n);
    }
  }
  if (wanted.quadratures > 0) {
    CVodeGetQuad(mem, &t, s.quadrature.get());
    if (quadrature) {
      std::memcpy(quadrature, N_VGetArrayPointer(s.quadrature.get()),
                  sizeof(double) * wanted.quadratures);
    }
  }
  return status;
}

}  // namespace nauplius::hamiltonian
