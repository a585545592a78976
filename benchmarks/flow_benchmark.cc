// One normal-flow integration over [0, 2π] at rtol 1e-10 (issue target: with Φ ≤ 5 ms),
// without Φ, with Φ as one augmented plain ODE, and with CVODES staggered sensitivities.
// Starting point: node 0 of the elastica reference extremal (tests/data/reference), a
// realistic, strongly rotating costate.
#include <benchmark/benchmark.h>

#include <numbers>

#include "nauplius/hamiltonian/normal_flow.h"

namespace {

using nauplius::hamiltonian::FlowOptions;
using nauplius::hamiltonian::IntegrationStatus;
using nauplius::hamiltonian::NormalFlow;
using nauplius::hamiltonian::SensitivityMethod;

const double kElasticaNode0[10] = {0.0,
                                   0.0,
                                   2.3408189087849296,
                                   2.3678205978360394,
                                   6.034513842117145,
                                   14.47612112096053,
                                   72.38060560480295,
                                   -8.801943973594447,
                                   5.101703559935532,
                                   -13.903647533531545};

// Node 0 of reference row (a) (x(T), y(T)) = (0.1, 0.1), stroke: a typical small stroke.
const double kRowANode0[10] = {0.0,
                               0.0,
                               -0.8583047250508424,
                               2.421602520259524,
                               3.861801406354542,
                               10.861723914010506,
                               10.861723914010499,
                               0.0,
                               -1.4276108712533613,
                               -1.4276108712298434};

// state.range(0): 0 = elastica start, 1 = row (a) start.
void RunFlow(benchmark::State& state, bool with_stm, SensitivityMethod method) {
  const double* start = state.range(0) == 0 ? kElasticaNode0 : kRowANode0;
  FlowOptions options;
  options.integrator.rtol = 1e-10;
  options.sensitivity_method = method;
  NormalFlow flow(nauplius::core::SwimmerModel{2}, options);
  double z[10], stm[100];
  IntegrationStatus status;
  for (auto _ : state) {
    std::copy(start, start + 10, z);
    status = flow.Propagate(0.0, 2.0 * std::numbers::pi, z, with_stm ? stm : nullptr);
    benchmark::DoNotOptimize(z);
  }
  if (!status.ok()) state.SkipWithError(status.message.c_str());
  state.counters["steps"] = double(status.steps);
  state.counters["rhs"] = double(status.rhs_evaluations);
  state.counters["sens_rhs"] = double(status.sensitivity_rhs_evaluations);
}

void BM_FlowWithoutStm(benchmark::State& state) {
  RunFlow(state, false, SensitivityMethod::kAugmented);
}
void BM_FlowWithStmAugmented(benchmark::State& state) {
  RunFlow(state, true, SensitivityMethod::kAugmented);
}
void BM_FlowWithStmStaggered(benchmark::State& state) {
  RunFlow(state, true, SensitivityMethod::kStaggered);
}

BENCHMARK(BM_FlowWithoutStm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowWithStmAugmented)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowWithStmStaggered)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {
void BM_VectorField(benchmark::State& state) {
  const nauplius::hamiltonian::NormalHamiltonian h(nauplius::core::SwimmerModel{2});
  double f[10];
  for (auto _ : state) {
    h.VectorField(kElasticaNode0, f);
    benchmark::DoNotOptimize(f);
  }
}
void BM_VectorFieldAndJacobian(benchmark::State& state) {
  const nauplius::hamiltonian::NormalHamiltonian h(nauplius::core::SwimmerModel{2});
  double f[10], jacobian[100];
  for (auto _ : state) {
    h.VectorFieldAndJacobian(kElasticaNode0, f, jacobian);
    benchmark::DoNotOptimize(jacobian);
  }
}
BENCHMARK(BM_VectorField);
BENCHMARK(BM_VectorFieldAndJacobian);
}  // namespace
