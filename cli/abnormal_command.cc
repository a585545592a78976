// `nauplius abnormal verify` (checks of docs/model.md §5, JSON as in docs/cli.md plus a table) and
// `nauplius abnormal flow` (the reduced abnormal Hamiltonian flow from a given (q0, p0)).
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <iostream>
#include <memory>

#include "nauplius/abnormal/abnormal_json.h"
#include "nauplius/abnormal/reduced_flow_run.h"
#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/abnormal_flow.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

struct VerifyOptions {
  OutputOptions output;
};

int RunVerify(const VerifyOptions& options) {
  options.output.Validate();
  const abnormal::AbnormalReport report = abnormal::VerifyAbnormalClaims();
  const bool all_corrected_hold = abnormal::CorrectedFormulasHold(report);
  const auto findings = abnormal::Findings(report);
  if (!options.output.text()) {
    EmitJson(options.output, abnormal::AbnormalReportJson(report));
  } else {
    std::cout << fmt::format(
        "{:5} {:9} {:>3} {:>6} {:>6} {:>6} {:>5} {:>5} | {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} | "
        "{}\n",
        "curve", "formula", "k", "phi0", "x0", "y0", "c1", "c2", "horiz", "costate", "constr",
        "integr", "radius", "rate", "holds");
    for (const auto& v : report.curves) {
      const auto& c = v.checks;
      std::cout << fmt::format(
          "{:5} {:9} {:>3} {:>6.2f} {:>6.2f} {:>6.2f} {:>5.1f} {:>5.1f} | {:8.1e} {:8.1e} {:8.1e} "
          "{:8.1e} {:8.1e} {:8.1e} | {}\n",
          abnormal::CurveName(v.family), v.formula_name, v.params.k, v.params.phi0, v.params.x0,
          v.params.y0, v.params.c1, v.params.c2, c.horizontality, c.costate, c.constraints,
          c.integration, c.radius, c.rate, c.holds() ? "yes" : "NO");
    }
    std::cout << fmt::format(
        "tolerances: horizontality, costate, constraints {:.0e}; integration, radius, rate {:.0e} "
        "(t in [0, {:g}])\n\n",
        abnormal::kExactTolerance, abnormal::kIntegrationTolerance, abnormal::kCheckHorizon);
    for (const auto& line : findings) std::cout << line << '\n';
    const auto& f = report.reduced_flow;
    std::cout << fmt::format(
        "reduced abnormal flow (off S, annihilator of F1,F2,F3 of dimension {}): constraints drift "
        "{:.1e} over t in [0, 20], H drift {:.1e}, |u| in [{:.3g}, {:.3g}], a control vanishing "
        "identically: {}; started {:.0e} off the annihilator the constraints grow at most "
        "{:.2f}x\n",
        f.annihilator_dimension, f.constraint_drift, f.hamiltonian_drift, f.control_min,
        f.control_max, f.a_control_vanishes_identically ? "yes" : "no", f.off_annihilator_epsilon,
        f.off_annihilator_growth);
    std::cout << fmt::format(
        "strokes inside S1 and S2 (forth and back along the line): net motion {:.1e}\n",
        report.singular_stroke_net_motion);
  }
  return all_corrected_hold ? kExitSuccess : kExitNotConverged;
}

struct FlowOptions {
  OutputOptions output;
  IntegrationOptions integration;
  std::string q0, p0, horizon = "20";
  bool project = true;
};

// The reduced flow keeps ⟨p,F1⟩ = ⟨p,F2⟩ = ⟨p,F3⟩ = 0 only if it starts there; a run whose
// constraints drift beyond this (relative to |p|) did not follow an abnormal extremal.
constexpr double kAbnormalConstraintTolerance = 1e-6;

int RunAbnormalFlow(const FlowOptions& options) {
  const std::vector<double> q =
      shooting::ParseNumberList(options.q0, "--q0", 5, "x,y,phi,theta1,theta2");
  std::vector<double> p = shooting::ParseNumberList(options.p0, "--p0", 5, "p1,...,p5");
  options.output.Validate();
  const double horizon = ParseValue(options.horizon, "--T");
  if (!(horizon > 0.0) || !(horizon <= shooting::kMaxHorizon)) {
    throw core::InputError(fmt::format("--T must be a number in (0, {:g}]", shooting::kMaxHorizon));
  }
  hamiltonian::ReducedAbnormalFlow flow(core::SwimmerModel{2}, options.integration.ToIntegrator());
  const Eigen::Matrix<double, 5, 1> qv = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(q.data());
  if (options.project) {
    // Project p0 onto the annihilator of F1, F2, F3 at q0.
    const Eigen::Matrix<double, 3, 5> c = abnormal::AbnormalConstraintRows(qv);
    Eigen::VectorXd pv = Eigen::Map<const Eigen::VectorXd>(p.data(), 5);
    pv -= c.transpose() * (c * c.transpose()).ldlt().solve(c * pv);
    for (int i = 0; i < 5; ++i) p[i] = pv[i];
  }
  double z[10];
  for (int i = 0; i < 5; ++i) z[i] = q[i], z[5 + i] = p[i];
  const abnormal::ReducedFlowRun run = abnormal::TraceReducedFlow(flow, horizon, z);
  const auto& start = run.initial_constraints;
  const double initial = std::max({std::abs(start[0]), std::abs(start[1]), std::abs(start[2])});
  double p_norm = 0.0;
  for (double value : p) p_norm = std::max(p_norm, std::abs(value));
  const bool kept = run.status.ok() &&
                    run.constraint_drift <= kAbnormalConstraintTolerance * std::max(1.0, p_norm);
  std::string reason;
  if (!run.status.ok()) {
    reason = fmt::format("integration failed at t = {:.6g}: {}", run.status.t_reached,
                         run.status.message);
  } else if (!kept) {
    reason = fmt::format(
        "the abnormal constraints are not kept: max |<p,Fi>| = {:.3g} > {:.0e}{}",
        run.constraint_drift, kAbnormalConstraintTolerance,
        options.project ? "" : " (p0 is not in the annihilator of F1, F2, F3; drop --no-project)");
  }
  if (!options.output.text()) {
    nlohmann::json doc;
    doc["qT"] = std::vector<double>(z, z + 5);
    doc["pT"] = std::vector<double>(z + 5, z + 10);
    doc["p0"] = p;
    doc["initial_constraints"] = {start[0], start[1], start[2]};
    doc["constraint_drift"] = run.constraint_drift;
    doc["hamiltonian"] = run.hamiltonian;
    doc["hamiltonian_drift"] = run.hamiltonian_drift;
    doc["control_norm_range"] = {run.control_min, run.control_max};
    doc["T"] = horizon;
    doc["projected"] = options.project;
    doc["constraints_kept"] = kept;
    doc["status"] = kept ? "ok" : "not_kept";
    doc["reason"] = reason;
    EmitJson(options.output, doc);
  } else if (run.status.ok()) {
    if (initial > 1e-8) {
      std::cout << fmt::format(
          "note: p0 is not in the annihilator of F1, F2, F3 (max |<p,Fi>| = {:.2e})\n", initial);
    }
    std::cout << fmt::format("q(T) = ({:.10g}, {:.10g}, {:.10g}, {:.10g}, {:.10g})\n", z[0], z[1],
                             z[2], z[3], z[4]);
    std::cout << fmt::format("p(T) = ({:.10g}, {:.10g}, {:.10g}, {:.10g}, {:.10g})\n", z[5], z[6],
                             z[7], z[8], z[9]);
    std::cout << fmt::format(
        "max |<p,F1>|, |<p,F2>|, |<p,F3>| over [0, T]: {:.2e}; H drift {:.2e}; |u| in [{:.4g}, "
        "{:.4g}]\n",
        run.constraint_drift, run.hamiltonian_drift, run.control_min, run.control_max);
  }
  if (!kept) {
    std::cerr << "nauplius: " << reason << '\n';
    return kExitNotConverged;
  }
  return kExitSuccess;
}

}  // namespace

void RegisterAbnormalCommand(CLI::App& app, int& exit_status) {
  CLI::App* command = app.add_subcommand("abnormal", "Abnormal extremals (docs/model.md §5)");
  command->require_subcommand(1);
  auto verify = std::make_shared<VerifyOptions>();
  CLI::App* v = command->add_subcommand("verify", "Check the paper's abnormal curves and costates");
  AddOutputOptions(*v, verify->output);
  v->callback([verify, &exit_status] { exit_status = RunVerify(*verify); });

  auto flow = std::make_shared<FlowOptions>();
  flow->integration.rtol = 1e-12;
  flow->integration.atol = 1e-14;
  CLI::App* f = command->add_subcommand("flow", "Reduced abnormal Hamiltonian flow from (q0, p0)");
  f->add_option("--q0", flow->q0, "Initial state x,y,phi,theta1,theta2")
      ->required()
      ->type_name("X,Y,PHI,T1,T2");
  f->add_option("--p0", flow->p0, "Initial costate (5 numbers)")
      ->required()
      ->type_name("P1,...,P5");
  f->add_option("--T", flow->horizon, "Time horizon (expression)")->default_val("20");
  f->add_flag("--project,!--no-project", flow->project,
              "Project p0 onto the annihilator of F1, F2, F3 first (default; --no-project keeps "
              "p0 as given and fails if the constraints drift)");
  AddIntegrationOptions(*f, flow->integration);
  AddOutputOptions(*f, flow->output);
  f->callback([flow, &exit_status] { exit_status = RunAbnormalFlow(*flow); });
}

}  // namespace nauplius::cli
