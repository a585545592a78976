// `nauplius paper`: the paper's closed-form claims re-measured (abnormal/paper_claims.h), each
// verdict with the number behind it.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "nauplius/abnormal/paper_claims.h"
#include "nauplius/cli/command_support.h"

namespace nauplius::cli {

namespace {

int RunPaper(const OutputOptions& output) {
  output.Validate();
  const std::vector<abnormal::PaperClaim> claims = abnormal::MeasurePaperClaims();
  if (!output.text()) {
    nlohmann::json doc = nlohmann::json::array();
    for (const auto& c : claims) {
      doc.push_back({{"section", c.section},
                     {"claim", c.claim},
                     {"verdict", c.verdict},
                     {"measured", c.measured},
                     {"measure", c.measure},
                     {"note", c.note}});
    }
    EmitJson(output, nlohmann::json{{"claims", doc}});
    return kExitSuccess;
  }
  for (const auto& c : claims) {
    std::cout << fmt::format("§{:<2} {:<10} {}\n      {} = {:.3g}{}\n", c.section, c.verdict,
                             c.claim, c.measure, c.measured,
                             c.note.empty() ? "" : "\n      " + c.note);
  }
  return kExitSuccess;
}

}  // namespace

void RegisterPaperCommand(CLI::App& app, int& exit_status) {
  auto output = std::make_shared<OutputOptions>();
  CLI::App* command = app.add_subcommand(
      "paper", "Re-measure the paper's closed-form claims (docs/model.md §§ 2, 4, 5, 7)");
  AddOutputOptions(*command, *output);
  command->callback([output, &exit_status] { exit_status = RunPaper(*output); });
}

}  // namespace nauplius::cli
