// `nauplius brackets --at PHI,THETA1,THETA2`: F1..F10, det[F1..F5], the small growth vector
// and the singular set at a state with x = y = 0 (docs/cli.md; docs/model.md §4).
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/core/lie_brackets.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::cli {

namespace {

struct BracketsOptions {
  OutputOptions output;
  std::string at;
  int legs = 0;  // 0: from the number of values in --at
};

// The growth vector's entries of both JSON documents.
void AddGrowthJson(const core::GrowthVector& growth, nlohmann::json& doc) {
  doc["growth_vector"] = growth.dims;
  doc["rank_tolerance"] = core::kRankTolerance;
  doc["rank_margins"] = {{"smallest_kept", growth.smallest_kept},
                         {"largest_dropped", growth.largest_dropped}};
}

std::string Dims(const std::vector<int>& dims) {
  std::string text;
  for (std::size_t i = 0; i < dims.size(); ++i) text += (i ? "," : "") + std::to_string(dims[i]);
  return text;
}

// n ≠ 2 legs: the control fields F_i = (M⁻¹K_i, e_i) and the small growth vector of their
// span (docs/model.md §4, §10); F1..F10 and the singular sets S1, S2 are two-leg notions.
int RunManyLegBrackets(const BracketsOptions& options, const std::vector<double>& at) {
  const core::SwimmerModel model = core::DefaultModel(static_cast<int>(at.size()) - 1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.state_dim());
  for (std::size_t k = 0; k < at.size(); ++k) q[Eigen::Index(2 + k)] = at[k];
  const Eigen::MatrixXd fields = core::ControlFields(model, q);
  const core::GrowthVector growth = core::SmallGrowthVector(model, q);
  if (!options.output.text()) {
    nlohmann::json doc;
    doc["legs"] = model.legs;
    doc["rotational_resistance"] = model.rotational_resistance;
    doc["state"] = JsonArray(q);
    for (int i = 0; i < model.legs; ++i)
      doc["control_fields"].push_back(JsonArray(Eigen::VectorXd(fields.col(i))));
    AddGrowthJson(growth, doc);
    doc["full_rank"] = growth.full_rank;
    EmitJson(options.output, doc);
    return kExitSuccess;
  }
  std::cout << fmt::format("{} legs (M33 = {:g}), state (x, y, phi, theta1..theta{}) = (0, 0",
                           model.legs, model.rotational_resistance, model.legs);
  for (double v : at) std::cout << fmt::format(", {:.15g}", v);
  std::cout << ")\n";
  for (int i = 0; i < model.legs; ++i) {
    std::cout << fmt::format("  F{} (x, y, phi) = ({:.15e}, {:.15e}, {:.15e})\n", i + 1,
                             fields(0, i), fields(1, i), fields(2, i));
  }
  std::cout << fmt::format("small growth vector ({}){}\n", Dims(growth.dims),
                           growth.full_rank ? "   bracket-generating" : "   not full rank");
  return kExitSuccess;
}

// Tolerance in ψ for the paper's angle description, only used to cross-check the rank-based
// set (the two agree away from a ~1e-8 neighbourhood of S1 ∪ S2, see kRankTolerance).
constexpr double kAngleSetTolerance = 1e-8;

int RunBrackets(const BracketsOptions& options) {
  options.output.Validate();
  const std::vector<double> any =
      shooting::ParseNumberList(options.at, "--at", -1, "phi,theta1,...");
  if (options.legs == 0 && (any.size() < 2 || any.size() > core::kMaxLegs + 1)) {
    throw core::InputError(
        fmt::format("--at expects phi and 1 to {} leg angles (phi,theta1,...), got {} values",
                    core::kMaxLegs, any.size()));
  }
  const int legs = options.legs != 0 ? options.legs : static_cast<int>(any.size()) - 1;
  if (legs < 1 || legs > core::kMaxLegs) {
    throw core::InputError(fmt::format("--legs must be 1 to {}, got {}", core::kMaxLegs, legs));
  }
  if (static_cast<int>(any.size()) != legs + 1) {
    throw core::InputError(fmt::format("--at: expected {} values (phi,theta1..theta{}), got {}",
                                       legs + 1, legs, any.size()));
  }
  if (legs != 2) return RunManyLegBrackets(options, any);
  const std::vector<double>& at = any;
  const core::SwimmerModel model;
  Eigen::VectorXd q(5);
  q << 0.0, 0.0, at[0], at[1], at[2];
  const Eigen::Matrix<double, 5, 10> fields = core::PaperFields(model, q);
  const double det = core::FrameDeterminant(model, q);
  const double psi = at[1] - at[2];
  const double factor = core::PaperDeterminantFactor(psi);
  const core::GrowthVector growth = core::SmallGrowthVector(model, q);
  const core::SingularSet set = core::ClassifyByGrowth(growth);
  const core::SingularSet set_by_angle = core::ClassifyByAngle(psi, kAngleSetTolerance);

  if (!options.output.text()) {
    nlohmann::json doc;
    doc["state"] = JsonArray(q);
    nlohmann::json f;
    for (int k = 0; k < 10; ++k) f[core::PaperFieldName(k)] = JsonArray(fields.col(k));
    doc["fields"] = f;
    doc["det"] = det;
    doc["set"] = core::SingularSetName(set);
    doc["convention"] = core::kBracketConvention;
    doc["psi"] = psi;
    doc["set_by_angle"] = core::SingularSetName(set_by_angle);
    doc["det_paper_factor"] = factor;
    doc["det_over_paper_factor"] = factor != 0.0 ? nlohmann::json(det / factor) : nlohmann::json();
    AddGrowthJson(growth, doc);
    EmitJson(options.output, doc);
    return kExitSuccess;
  }
  std::cout << fmt::format("state (x, y, phi, theta1, theta2) = (0, 0, {:.15g}, {:.15g}, {:.15g})",
                           at[0], at[1], at[2])
            << fmt::format("   psi = theta1 - theta2 = {:.15g}\n", psi);
  std::cout << "bracket convention: " << core::kBracketConvention << "\n\n";
  std::cout << fmt::format("{:>5} {:>23} {:>23} {:>23} {:>8} {:>8}\n", "", "x", "y", "phi",
                           "theta1", "theta2");
  for (int k = 0; k < 10; ++k) {
    std::cout << fmt::format("{:>5} {:>23.15e} {:>23.15e} {:>23.15e} {:>8.3g} {:>8.3g}\n",
                             core::PaperFieldName(k), fields(0, k), fields(1, k), fields(2, k),
                             fields(3, k), fields(4, k));
  }
  std::cout << fmt::format("\ndet[F1..F5]                              = {:.15e}\n", det);
  std::cout << fmt::format("sin^4(psi/2)(25 cos 2psi + 120 cos psi + 79) = {:.15e}\n", factor);
  std::cout << fmt::format("small growth vector ({})   set: {}   (paper's angle test: {})\n",
                           Dims(growth.dims), core::SingularSetName(set),
                           core::SingularSetName(set_by_angle));
  return kExitSuccess;
}

}  // namespace

void RegisterBracketsCommand(CLI::App& app, int& exit_status) {
  auto options = std::make_shared<BracketsOptions>();
  CLI::App* command = app.add_subcommand(
      "brackets", "Control fields F1..F10, det[F1..F5], growth vector and singular set");
  command
      ->add_option("--at", options->at,
                   "State PHI,THETA1,...,THETAN (x = y = 0); numbers or expressions with pi")
      ->required()
      ->type_name("PHI,THETA1,THETA2");
  command
      ->add_option("--legs", options->legs,
                   "Number of legs N = 1..6 (default: from --at; N != 2 gives the control fields "
                   "and the growth vector)")
      ->type_name("N");
  AddOutputOptions(*command, options->output);
  command->callback([options, &exit_status] { exit_status = RunBrackets(*options); });
}

}  // namespace nauplius::cli
