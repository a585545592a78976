#include "nauplius/shooting/io/analyze_run.h"

#include <fmt/format.h>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/analysis/elastica_fit.h"
#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/io/json_input.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/io/result_json.h"

namespace nauplius::shooting {

namespace {

// The problem a shoot JSON was computed for, with one segment per interval of its nodes.
ProblemSpec ProblemOfFile(const nlohmann::json& doc, const std::string& where) {
  if (!doc.is_object() || !doc.contains("bc") || !doc["bc"].is_string() || !doc.contains("T") ||
      !doc["T"].is_number()) {
    throw core::InputError(where + ": not a shoot JSON (needs \"bc\" and \"T\")");
  }
  if (!doc.contains("nodes") || !doc["nodes"].is_array() || doc["nodes"].size() < 2) {
    throw core::InputError(where + ": has no \"nodes\" (write it with shoot --json)");
  }
  ProblemRequest request;
  request.bc = doc["bc"].get<std::string>();
  request.horizon = fmt::format("{:.17g}", doc["T"].get<double>());
  request.box = doc.contains("box") && doc["box"].is_boolean() && doc["box"].get<bool>();
  request.segments = static_cast<int>(doc["nodes"].size()) - 1;
  request.examples_directory = DefaultExamplesDirectory();
  return ResolveProblem(request);
}

nlohmann::json ElasticaJson(const EulerElasticaFit& fit) {
  nlohmann::json doc = {{"fitted", fit.fitted}, {"is_elastica", fit.is_elastica()}};
  if (!fit.fitted) {
    doc["message"] = fit.message;
    return doc;
  }
  doc["curvature"] = {{"x", fit.a}, {"y", fit.b}, {"constant", fit.c}};
  doc["relative_residual"] = fit.relative_residual;
  doc["tolerance"] = kElasticaResidualTolerance;
  doc["samples"] = fit.samples_used;
  doc["samples_near_cusps"] = fit.samples_excluded;
  return doc;
}

Extremal Reverified(const std::string& text, const std::string& where, const ProblemSpec& spec,
                    const core::StopToken& stop) {
  const Guess guess = ParseGuess(text, where, spec.problem);
  hamiltonian::IntegratorOptions integrator;
  integrator.rtol = kShootingRtol;
  integrator.atol = kShootingAtol;
  integrator.stop = stop;
  const ExtremalOptions options = ExtremalOptions::ForIntegrator(integrator, spec.box);
  return VerifyNodes(spec.problem, guess.structure, guess.nodes, options);
}

}  // namespace

Extremal ReverifyShootJson(const std::string& text, const std::string& where,
                           const core::StopToken& stop) {
  const ProblemSpec spec = ProblemOfFile(ParseJsonInput(text, where), where);
  return Reverified(text, where, spec, stop);
}

AnalyzeOutcome AnalyzeShootJson(const std::string& text, const std::string& where,
                                const AnalyzeSettings& settings) {
  if (!(settings.scan_horizon >= 0.0) || settings.scan_horizon > kMaxHorizon) {
    throw core::InputError(fmt::format("--conjugate-horizon must be in [0, {:g}]", kMaxHorizon));
  }
  const ProblemSpec spec = ProblemOfFile(ParseJsonInput(text, where), where);
  const Extremal extremal = Reverified(text, where, spec, settings.stop);
  SecondOrderOptions so_options;
  so_options.scan_horizon = settings.scan_horizon;
  so_options.stop = settings.stop;
  const SecondOrder so = AnalyzeSecondOrder(spec.problem, extremal, so_options);
  const EulerElasticaFit fit =
      FitEulerElastica(extremal.verification.times, extremal.verification.states);
  AnalyzeOutcome outcome;
  outcome.converged = extremal.converged();
  outcome.document = {{"bc", spec.bc_text},
                      {"T", spec.problem.horizon},
                      {"converged", extremal.converged()},
                      {"energy", extremal.energy()},
                      {"residual", extremal.verification.residual},
                      {"unmet", extremal.verification.unmet_messages()},
                      {"second_order", SecondOrderJson(so)},
                      {"elastica_fit", ElasticaJson(fit)}};
  return outcome;
}

}  // namespace nauplius::shooting
