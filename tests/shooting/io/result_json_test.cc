// The shoot report of a box stage that verified nothing (docs/json.md, `search.box_candidates`;
// docs/box.md B9): its lowest direct solution, that chain's Richardson limit and the last
// outcome are in the one-line reason, and every candidate is in the JSON.
#include "nauplius/shooting/io/result_json.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace nauplius::shooting {
namespace {

BoxCandidate Candidate(std::string label, std::vector<double> energies, bool converged) {
  BoxCandidate c;
  c.label = std::move(label);
  for (std::size_t i = 0; i < energies.size(); ++i) c.intervals.push_back(100 << i);
  c.direct_energies = std::move(energies);
  c.attempts = {{"interior", converged ? "converged" : "H drift 4.51e-07 > 1e-08"}};
  c.converged = converged;
  c.energy = converged ? 5.5 : 0.0;
  return c;
}

TEST(ResultJsonTest, AnUnverifiedBoxStageSaysHowCloseItCame) {
  GlobalSearchResult found;
  found.outside_box.emplace_back();
  found.outside_box.back().verification.box_violation = 0.00594;
  found.box_candidates = {Candidate("box loop, 2 laps", {4.83388, 4.82892, 4.82767}, false),
                          Candidate("box loop, 1 laps", {4.9, 4.85}, false)};
  const ShootReport report = SearchReport(found, 1);
  EXPECT_EQ(report.status, ShootStatus::kOutsideBox);
  const double limit = 4.82767 - (4.82892 - 4.82767) / 3;  // order 2, the last two grids
  EXPECT_NE(report.reason.find(fmt::format("E = 4.82767 at N = 400, Richardson limit {:.6g} "
                                           "(box loop, 2 laps)",
                                           limit)),
            std::string::npos)
      << report.reason;
  EXPECT_NE(report.reason.find("last: H drift 4.51e-07 > 1e-08"), std::string::npos);
  EXPECT_EQ(report.reason.find('\n'), std::string::npos);

  const nlohmann::json list = BoxCandidatesJson(found);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["intervals"], nlohmann::json({100, 200, 400}));
  EXPECT_TRUE(list[0]["energy"].is_null());
  EXPECT_EQ(list[1]["attempts"][0]["structure"], "interior");
}

TEST(ResultJsonTest, AVerifiedBoxStageAddsNothingToTheReason) {
  GlobalSearchResult found;
  found.outside_box.emplace_back();
  found.box_candidates = {Candidate("box loop, 2 laps", {5.7, 5.6}, true)};
  const ShootReport report = SearchReport(found, 1);
  EXPECT_EQ(report.reason.find("inside the box"), std::string::npos) << report.reason;
  EXPECT_EQ(BoxCandidatesJson(found)[0]["energy"], 5.5);
}

}  // namespace
}  // namespace nauplius::shooting
