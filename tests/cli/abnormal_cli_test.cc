// `nauplius abnormal verify` and `abnormal flow` (docs/cli.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "tests/cli/cli_test_support.h"

namespace nauplius::testing {
namespace {

TEST(AbnormalCliTest, VerifyJsonFollowsContract) {
  const CommandResult r = RunNauplius("abnormal verify --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  std::set<std::string> names, formulas;
  for (const auto& curve : doc["curves"]) {
    names.insert(curve["name"].get<std::string>());
    formulas.insert(curve["name"].get<std::string>() + "/" + curve["formula"].get<std::string>());
    for (const char* key :
         {"horizontality", "costate", "constraints", "integration", "radius", "rate"}) {
      EXPECT_TRUE(curve["checks"][key].is_number()) << key;
    }
    for (const char* key : {"k", "phi0", "x0", "y0", "c1", "c2"})
      EXPECT_TRUE(curve["params"].contains(key));
    EXPECT_TRUE(curve["holds"].is_boolean());
    const std::string formula = curve["formula"].get<std::string>();
    EXPECT_TRUE(formula == "printed" || formula == "corrected") << formula;
  }
  EXPECT_EQ(names, (std::set<std::string>{"q2", "q1+", "q1-"}));
  // The general q² covector family is reported apart from the contract's list.
  ASSERT_FALSE(doc["general_curves"].empty());
  for (const auto& curve : doc["general_curves"]) EXPECT_EQ(curve["name"], "q2");
  // A corrected entry for each printed formula that fails (q1+, q1-).
  EXPECT_TRUE(formulas.count("q1+/corrected"));
  EXPECT_TRUE(formulas.count("q1-/corrected"));
  EXPECT_TRUE(doc["reduced_flow"]["constraint_drift"].is_number());
  const CommandResult text = RunNauplius("abnormal verify");
  EXPECT_NE(text.out.find("q1-: the curve holds"), std::string::npos) << text.out;
}

TEST(AbnormalCliTest, FlowKeepsConstraintsAndRejectsBadInput) {
  const CommandResult r =
      RunNauplius("abnormal flow --q0 0,0,0.3,1,4 --p0 1,2,3,4,5 --project --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LE(nlohmann::json::parse(r.out)["constraint_drift"].get<double>(), 1e-9);
  for (const auto& [arguments, message] :
       {std::pair{"abnormal flow --q0 0,0,0.3,1,4 --p0 1,2,3,4", "--p0 expects 5"},
        std::pair{"abnormal flow --q0 0,0,0.3,1,4 --p0 1,2,3,4,5 --T 0", "--T must be a number in"},
        std::pair{"abnormal", "subcommand"}}) {
    const CommandResult bad = RunNauplius(arguments);
    EXPECT_EQ(bad.status, 2) << arguments;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
  }
}

}  // namespace
}  // namespace nauplius::testing

namespace nauplius::testing {
namespace {

TEST(PaperCliTest, ReportsEveryClaimWithAVerdict) {
  const CommandResult r = RunNauplius("paper --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto claims = nlohmann::json::parse(r.out)["claims"];
  ASSERT_GE(claims.size(), 15u);
  int refuted_or_corrected = 0;
  for (const auto& c : claims) {
    const std::string verdict = c["verdict"];
    EXPECT_TRUE(verdict == "confirmed" || verdict == "refuted" || verdict == "corrected")
        << verdict;
    refuted_or_corrected += verdict != "confirmed";
    EXPECT_TRUE(c["measured"].is_number());
  }
  // The printed p1 (both branches) and the printed triangle position (independent checks in
  // tests/abnormal and tests/hamiltonian) are the claims that do not hold as printed.
  EXPECT_EQ(refuted_or_corrected, 3);
}

}  // namespace
}  // namespace nauplius::testing
