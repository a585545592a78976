#include "nauplius/shooting/io/result_json.h"

#include <fmt/format.h>

#include "nauplius/hamiltonian/normal_hamiltonian.h"
#include "nauplius/shooting/io/figure_spec.h"

namespace nauplius::shooting {

namespace {

nlohmann::json Array(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(x);
  return a;
}

nlohmann::json NodesJson(const Extremal& extremal, double horizon) {
  const std::vector<double> times = extremal.structure.NodeTimes(horizon);
  nlohmann::json list = nlohmann::json::array();
  for (Eigen::Index k = 0; k < extremal.nodes.cols(); ++k) {
    nlohmann::json node = {times[std::size_t(k)]};
    for (int i = 0; i < 10; ++i) node.push_back(extremal.nodes(i, k));
    list.push_back(node);
  }
  return list;
}

nlohmann::json MultipliersJson(const Verification& v) {
  nlohmann::json arcs = nlohmann::json::array();
  for (const ArcMultiplier& m : v.arc_multipliers) {
    arcs.push_back({{"face", m.face.name()},
                    {"t0", m.t0},
                    {"t1", m.t1},
                    {"eta_min", m.eta_min},
                    {"eta_max", m.eta_max}});
  }
  nlohmann::json ends = nlohmann::json::array();
  for (const EndpointMultiplier& m : v.endpoint_multipliers) {
    ends.push_back({{"face", m.face.name()}, {"at", m.at_end ? "T" : "0"}, {"value", m.value}});
  }
  return {{"boundary_arcs", arcs}, {"endpoints", ends}};
}

nlohmann::json VerificationJson(const ProblemSpec& spec, const Verification& v) {
  return {{"rtol", v.rtol},
          {"atol", v.atol},
          {"residual_tolerance", kVerifiedResidual},
          {"H_drift_tolerance", kVerifiedHamiltonianDrift},
          {"energy_tolerance", kVerifiedEnergyAgreement},
          {"box_tolerance", spec.box ? nlohmann::json(kBoxTolerance) : nlohmann::json()},
          {"continuity_residual", v.continuity_residual},
          {"boundary_residual", v.boundary_residual},
          {"transversality_residual", v.transversality_residual},
          {"worst_equation", v.worst_equation},
          {"H", v.hamiltonian},
          {"energy_quadrature", v.energy_quadrature},
          {"unmet", v.unmet_messages()}};
}

nlohmann::json SolveJson(const Extremal& extremal) {
  return {{"segments", extremal.structure.total_segments()},
          {"termination", TerminationName(extremal.solve.termination)},
          {"iterations", extremal.solve.iterations},
          {"integrations", extremal.solve.integrations},
          {"seconds", extremal.solve.seconds},
          {"final_residual", extremal.solve.final_residual},
          {"message", extremal.solve.message},
          {"gauges", extremal.gauges.why},
          {"phase_condition", extremal.gauges.time_shift_phase}};
}

nlohmann::json TurningJson(const std::vector<TurningPoint>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& t : list) {
    a.push_back({{"value", t.value},
                 {"energy", t.energy},
                 {"after_point", t.after_point},
                 {"located", t.located}});
  }
  return a;
}

nlohmann::json ContinuationPointJson(const ProblemSpec& spec, const ContinuationPoint& p) {
  nlohmann::json point = ExtremalJson(spec, p.extremal, false);
  for (const char* key : {"verification", "solve", "bc", "T", "qT"}) point.erase(key);
  point["value"] = p.value;
  point["converged"] = p.extremal.converged();
  point["tangent_parameter"] = p.tangent_parameter;
  point["corrector_iterations"] = p.corrector_iterations;
  return point;
}

}  // namespace

nlohmann::json ArcsJson(const Extremal& extremal, double horizon) {
  return ArcsJson(extremal.structure, horizon);
}

nlohmann::json ArcsJson(const ArcStructure& s, double horizon) {
  nlohmann::json arcs = nlohmann::json::array();
  for (int a = 0; a < s.arc_count(); ++a) {
    nlohmann::json arc = {{"kind", s.arcs[a].kind == ArcKind::kInterior ? "interior" : "boundary"},
                          {"t0", s.arc_start(a, horizon)},
                          {"t1", s.arc_end(a, horizon)},
                          {"segments", s.arcs[a].segments}};
    if (s.arcs[a].kind == ArcKind::kBoundary) arc["face"] = s.arcs[a].face.name();
    arcs.push_back(arc);
  }
  return arcs;
}

nlohmann::json EndFacesJson(const Extremal& extremal) { return EndFacesJson(extremal.structure); }

nlohmann::json EndFacesJson(const ArcStructure& structure) {
  nlohmann::json faces = nlohmann::json::array();
  for (const EndFace& e : structure.end_faces) {
    faces.push_back({{"at", e.at_end ? "T" : "0"}, {"face", e.face.name()}});
  }
  return faces;
}

nlohmann::json SecondOrderJson(const SecondOrder& so) {
  nlohmann::json doc = {{"test", SecondOrderTestName(so.test)},
                        {"verdict", SecondOrderVerdictName(so.verdict)},
                        {"reason", so.reason},
                        {"conjugate_times", so.scan.times},
                        {"variations", so.variations},
                        {"quotiented", so.quotiented},
                        {"symmetries", so.symmetries},
                        {"corank", so.scan.trivial},
                        {"held_arcs", so.held_arcs},
                        {"held_ends", so.held_ends},
                        {"sigma_min_at_T", so.scan.sigma_min_at_end},
                        {"asymmetry", so.asymmetry}};
  doc["first_conjugate_time"] =
      so.first_conjugate_time ? nlohmann::json(*so.first_conjugate_time) : nlohmann::json(nullptr);
  doc["margin"] = so.margin ? nlohmann::json(*so.margin) : nlohmann::json(nullptr);
  doc["margin_tolerance"] = so.margin_tolerance;
  return doc;
}

const SecondOrder* ShootReport::SecondOrderOf(const Extremal* extremal) const {
  const auto found = second_order.find(extremal);
  return found == second_order.end() ? nullptr : &found->second;
}

nlohmann::json ExtremalJson(const ProblemSpec& spec, const Extremal& extremal, bool with_nodes,
                            const SecondOrder* second_order) {
  const auto& v = extremal.verification;
  const auto& nodes = extremal.nodes;
  nlohmann::json doc;
  doc["converged"] = v.converged;
  doc["energy"] = v.energy;
  doc["residual"] = v.residual;
  doc["H_drift"] = v.hamiltonian_drift;
  doc["box_violation"] = v.box_violation;
  // An attempt that never got nodes (nothing to start from) has no end values.
  const bool any = nodes.cols() > 0;
  doc["q0"] = any ? Array(nodes.col(0).head(5)) : nlohmann::json(nullptr);
  doc["qT"] = any ? Array(nodes.col(nodes.cols() - 1).head(5)) : nlohmann::json(nullptr);
  doc["p0"] = any ? Array(nodes.col(0).tail(5)) : nlohmann::json(nullptr);
  doc["T"] = spec.problem.horizon;
  doc["bc"] = spec.bc_text;
  doc["arcs"] = ArcsJson(extremal, spec.problem.horizon);
  doc["end_faces"] = EndFacesJson(extremal);
  doc["multipliers"] = MultipliersJson(v);
  if (with_nodes) doc["nodes"] = NodesJson(extremal, spec.problem.horizon);
  doc["verification"] = VerificationJson(spec, v);
  doc["solve"] = SolveJson(extremal);
  doc["second_order"] = second_order ? SecondOrderJson(*second_order) : nlohmann::json(nullptr);
  return doc;
}

nlohmann::json ExtremalSummaryJson(const ProblemSpec& spec, const Extremal& extremal,
                                   const SecondOrder* second_order) {
  const auto& v = extremal.verification;
  return {{"second_order", second_order ? SecondOrderJson(*second_order) : nlohmann::json(nullptr)},
          {"converged", v.converged},
          {"energy", v.energy},
          {"residual", v.residual},
          {"box_violation", v.box_violation},
          {"q0", extremal.nodes.cols() > 0 ? Array(extremal.nodes.col(0).head(5))
                                           : nlohmann::json(nullptr)},
          {"p0", extremal.nodes.cols() > 0 ? Array(extremal.nodes.col(0).tail(5))
                                           : nlohmann::json(nullptr)},
          {"arcs", ArcsJson(extremal, spec.problem.horizon)}};
}

nlohmann::json ShootJson(const ProblemSpec& spec, const ShootReport& report) {
  nlohmann::json doc;
  if (report.best) {
    doc = ExtremalJson(spec, *report.best, true, report.SecondOrderOf(report.best));
  } else {
    doc["converged"] = false;
    doc["energy"] = nullptr;
    doc["T"] = spec.problem.horizon;
    doc["bc"] = spec.bc_text;
  }
  doc["status"] = ShootStatusName(report.status);
  doc["cut_short"] = report.cut_short;
  doc["reason"] = report.reason;
  doc["extremals"] = nlohmann::json::array();
  for (const Extremal* e : report.extremals) {
    doc["extremals"].push_back(ExtremalSummaryJson(spec, *e, report.SecondOrderOf(e)));
  }
  if (!spec.name.empty()) doc["case"] = spec.name;
  if (spec.paper_energy) doc["paper_energy"] = *spec.paper_energy;
  if (spec.peer_energy) doc["peer_energy"] = *spec.peer_energy;
  doc["box"] = spec.box;
  if (report.search) {
    const GlobalSearchResult& found = *report.search;
    nlohmann::json stats = {{"starts", found.candidates},
                            {"seed", report.seed},
                            {"direct_solutions", found.direct_converged},
                            {"shooting_runs", found.shooting_runs},
                            {"converged_runs", found.converged_runs},
                            {"distinct", found.extremals.size()},
                            {"seconds", found.seconds},
                            {"direct_seconds", found.direct_seconds},
                            {"time_limited", found.time_limited},
                            {"stop", SearchStopName(found.stop)},
                            {"stop_reason", found.stop_message},
                            {"best_origin",
                             {{"stage", SearchStageName(found.best_origin.stage)},
                              {"candidate", found.best_origin.candidate},
                              {"tier", found.best_origin.tier},
                              {"label", found.best_origin.label}}}};
    if (found.best_origin.box_route) {
      stats["best_origin"]["route"] = BoxRouteName(*found.best_origin.box_route);
    }
    if (!found.outside_box.empty()) {
      stats["outside_box"] = nlohmann::json::array();
      for (const auto& e : found.outside_box)
        stats["outside_box"].push_back(ExtremalSummaryJson(spec, e));
    }
    if (!found.box_candidates.empty()) stats["box_candidates"] = BoxCandidatesJson(found);
    doc["search"] = stats;
  }
  return doc;
}

nlohmann::json SweepJson(const ProblemSpec& spec, const std::string& vary,
                         const std::string& method, const SweepOutcome& outcome, int probe_every) {
  const ContinuationResult& result = outcome.result;
  nlohmann::json doc;
  doc["vary"] = vary;
  doc["bc"] = spec.bc_text;
  doc["method"] = method;
  doc["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < result.points.size(); ++i) {
    nlohmann::json point = ContinuationPointJson(spec, result.points[i]);
    if (i < outcome.point_second_order.size()) {
      point["second_order"] = SecondOrderJson(outcome.point_second_order[i]);
    }
    doc["points"].push_back(point);
  }
  // The requested grid: one (lowest converged) point per value reached, on whichever branch.
  doc["grid"] = nlohmann::json::array();
  for (std::size_t i = 0; i < result.grid.size(); ++i) {
    nlohmann::json point = ContinuationPointJson(spec, result.grid[i]);
    if (i < outcome.grid_second_order.size()) {
      point["second_order"] = SecondOrderJson(outcome.grid_second_order[i]);
    }
    doc["grid"].push_back(point);
  }
  doc["verdict_events"] = nlohmann::json::array();
  for (const VerdictEvent& e : outcome.verdict_events) {
    nlohmann::json event = {{"from_value", e.from_value},
                            {"to_value", e.to_value},
                            {"before", SecondOrderVerdictName(e.before)},
                            {"after", SecondOrderVerdictName(e.after)},
                            {"at_fold", e.at_fold},
                            {"at_branch_point", e.at_branch_point},
                            {"located", e.located},
                            {"note", e.note}};
    if (e.located) {
      event["value"] = e.value;
      event["bracket"] = {e.lo, e.hi};
      event["energy"] = e.energy;
    }
    doc["verdict_events"].push_back(std::move(event));
  }
  doc["folds"] = TurningJson(result.folds);
  doc["branch_points"] = TurningJson(result.branch_points);
  doc["jumps"] = nlohmann::json::array();
  for (const auto& j : result.jumps) {
    doc["jumps"].push_back({{"value", j.value},
                            {"from_energy", j.from_energy},
                            {"to_energy", j.to_energy},
                            {"after_point", j.after_point}});
  }
  doc["structure_events"] = nlohmann::json::array();
  for (const auto& e : result.structure_events) {
    doc["structure_events"].push_back({{"from_value", e.from_value},
                                       {"to_value", e.to_value},
                                       {"kind", StructureEventName(e.kind)},
                                       {"before", e.before},
                                       {"after", e.after}});
  }
  doc["sample_legs"] = nlohmann::json::array();
  for (const SampleLegPath& legs : SweepSampleLegPaths(result)) {
    doc["sample_legs"].push_back({{"value", legs.value},
                                  {"energy", legs.energy},
                                  {"theta1", legs.theta1},
                                  {"theta2", legs.theta2}});
  }
  doc["completed"] = result.completed();
  doc["status"] = ContinuationStatusName(result.status);
  doc["reason"] = result.message;
  doc["probe_every"] = probe_every;
  doc["box"] = spec.box;
  doc["seconds"] = result.seconds;
  doc["integrations"] = result.integrations;
  return doc;
}

TrajectoryTable Trajectory(const Extremal& extremal) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  TrajectoryTable table;
  table.header = {"t",  "x",    "y",       "phi",     "theta1", "theta2", "px",
                  "py", "pphi", "ptheta1", "ptheta2", "u1",     "u2",     "arc"};
  const auto& v = extremal.verification;
  // CVODES' first internal step of a segment can be ~1e-15 long: rows closer than this to the
  // previous one are dropped (the last one, at T, replaces its neighbour), so t increases by
  // at least kMinRowSpacing·T.
  const double spacing = kMinRowSpacing * std::max(1.0, v.times.empty() ? 1.0 : v.times.back());
  for (std::size_t i = 0; i < v.times.size(); ++i) {
    const bool last = i + 1 == v.times.size();
    if (!table.rows.empty() && v.times[i] - table.rows.back()[0] < spacing) {
      if (!last || table.rows.size() == 1 || v.times[i] <= table.rows.back()[0]) continue;
      table.rows.pop_back();
    }
    std::vector<double> row = {v.times[i]};
    row.insert(row.end(), v.states[i].data(), v.states[i].data() + 10);
    // On a boundary arc the resting leg's control is 0: its P_i vanishes (verification.h).
    double u[2];
    h.Controls(v.states[i].data(), u);
    row.push_back(u[0]);
    row.push_back(u[1]);
    row.push_back(i < v.arcs.size() ? double(v.arcs[i]) : 0.0);
    table.rows.push_back(std::move(row));
  }
  return table;
}

const char* ShootStatusName(ShootStatus status) {
  switch (status) {
    case ShootStatus::kConverged:
      return "converged";
    case ShootStatus::kNotConverged:
      return "not_converged";
    case ShootStatus::kOutsideBox:
      return "outside_box";
    case ShootStatus::kNoStart:
      return "no_start";
    case ShootStatus::kStopped:
      return "stopped";
    case ShootStatus::kNoLocalMin:
      return "no_local_min";
  }
  return "unknown";
}

namespace {

// The box stage's lowest direct solution that verified nothing, in words (docs/box.md B9):
// its energy on the finest grid reached, the order-2 Richardson limit of its last two grids,
// and the outcome of its last structure; empty when every box candidate converged.
std::string UnverifiedBoxCandidate(const GlobalSearchResult& found) {
  const BoxCandidate* lowest = nullptr;
  for (const BoxCandidate& c : found.box_candidates) {
    if (c.converged || c.direct_energies.empty()) continue;
    if (!lowest || c.direct_energies.back() < lowest->direct_energies.back()) lowest = &c;
  }
  if (!lowest) return "";
  const std::vector<double>& e = lowest->direct_energies;
  const std::string limit = e.size() < 2 ? ""
                                         : fmt::format(", Richardson limit {:.6g}",
                                                       e.back() - (e[e.size() - 2] - e.back()) / 3);
  return fmt::format(
      "; inside the box the direct transcription reaches E = {:.6g} at N = {}{} ({}), but no "
      "multi-arc extremal verified (last: {})",
      e.back(), lowest->intervals.back(), limit, lowest->label,
      lowest->attempts.empty() ? "none tried" : lowest->attempts.back().outcome);
}

}  // namespace

nlohmann::json BoxCandidatesJson(const GlobalSearchResult& found) {
  nlohmann::json list = nlohmann::json::array();
  for (const BoxCandidate& c : found.box_candidates) {
    nlohmann::json attempts = nlohmann::json::array();
    for (const BoxSolveAttempt& a : c.attempts) {
      attempts.push_back({{"structure", a.structure}, {"outcome", a.outcome}});
    }
    nlohmann::json entry = {{"label", c.label},         {"route", BoxRouteName(c.route)},
                            {"intervals", c.intervals}, {"direct_energies", c.direct_energies},
                            {"converged", c.converged}, {"attempts", attempts}};
    entry["energy"] = c.converged ? nlohmann::json(c.energy) : nlohmann::json(nullptr);
    list.push_back(entry);
  }
  return list;
}

ShootReport SearchReport(const GlobalSearchResult& found, unsigned seed) {
  ShootReport report;
  report.search = &found;
  report.seed = seed;
  for (const auto& e : found.extremals) report.extremals.push_back(&e);
  // What cut the search short, in its own words ("stopped: deadline", "stopped: interrupted").
  const std::string limited = found.time_limited ? " (" + found.stop_message + ")" : "";
  report.cut_short = found.time_limited;
  if (!found.extremals.empty()) {
    report.best = &found.extremals.front();
    report.status = ShootStatus::kConverged;
    report.reason =
        fmt::format("lowest of {} distinct converged extremals{}", found.extremals.size(), limited);
  } else if (!found.outside_box.empty()) {
    report.best = &found.outside_box.front();
    report.status = ShootStatus::kOutsideBox;
    report.reason = fmt::format("the extremals found leave the leg box (by {:.3g}){}{}",
                                report.best->verification.box_violation,
                                UnverifiedBoxCandidate(found), limited);
  } else if (found.any_attempt) {
    report.best = &found.best_failed;
    report.status = found.time_limited ? ShootStatus::kStopped : ShootStatus::kNotConverged;
    report.reason = fmt::format("no shooting run converged ({} runs){}{}", found.shooting_runs,
                                UnverifiedBoxCandidate(found), limited);
  } else {
    report.status = found.time_limited ? ShootStatus::kStopped : ShootStatus::kNoStart;
    report.reason = fmt::format("the global search found no usable start ({} candidates){}",
                                found.candidates, limited);
  }
  return report;
}

ShootReport LocalSolveReport(const Extremal& extremal) {
  ShootReport report;
  report.best = &extremal;
  if (extremal.converged()) {
    report.extremals = {&extremal};
    report.status = ShootStatus::kConverged;
    report.reason = "converged from the guess";
    return report;
  }
  const bool stopped = extremal.solve.termination == ShootingTermination::kStopped;
  report.status = stopped ? ShootStatus::kStopped : ShootStatus::kNotConverged;
  report.cut_short = stopped;
  const auto unmet = extremal.verification.unmet_messages();
  // A stopped solve's re-integration fails too (same deadline): the solve's message says why.
  report.reason = "not converged from the guess (" +
                  (unmet.empty() || stopped ? extremal.solve.message : unmet.front()) + ")";
  return report;
}

}  // namespace nauplius::shooting
