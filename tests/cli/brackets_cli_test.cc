// `nauplius brackets` as a user runs it: JSON contract of docs/cli.md, text output, bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_test_support.h"

namespace nauplius::testing {
namespace {

TEST(BracketsCliTest, JsonFollowsContract) {
  const CommandResult r = RunNauplius("brackets --at 0,0.5,2 --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["fields"].size(), 10u);
  for (int k = 1; k <= 10; ++k)
    EXPECT_EQ(doc["fields"][std::string("F").append(std::to_string(k))].size(), 5u);
  EXPECT_TRUE(doc["det"].is_number());
  EXPECT_EQ(doc["growth_vector"], nlohmann::json::parse("[2,3,5]"));
  EXPECT_EQ(doc["set"], "regular");
  EXPECT_EQ(doc["convention"], "[X,Y]=DY X - DX Y");
  // F1 at this state, independently: tests/data/reference/brackets.json (state 1).
  EXPECT_NEAR(doc["fields"]["F1"][1].get<double>(), -0.259281473478678331793267, 1e-14);
}

TEST(BracketsCliTest, SingularSetsByExpression) {
  const CommandResult s2 = RunNauplius("brackets --at '0.3,1.2,1.2+2*pi' --json -");
  ASSERT_EQ(s2.status, 0) << s2.err;
  EXPECT_EQ(nlohmann::json::parse(s2.out)["set"], "S2");
  EXPECT_EQ(nlohmann::json::parse(s2.out)["growth_vector"], nlohmann::json::parse("[2,2,3,4,5]"));
}

TEST(BracketsCliTest, TextOutputAndJsonFile) {
  const std::string path = TempPath("brackets.json");
  const CommandResult r = RunNauplius("brackets --at 0,0.5,2 --json " + path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty());  // --json given: no text on stdout
  // The file holds the same document as --json - (docs/json.md), read back.
  std::ifstream file(path);
  ASSERT_TRUE(file.good()) << path;
  const auto doc = nlohmann::json::parse(file);
  const auto reference = nlohmann::json::parse(RunNauplius("brackets --at 0,0.5,2 --json -").out);
  EXPECT_EQ(doc, reference);
  EXPECT_EQ(doc["growth_vector"], nlohmann::json::parse("[2,3,5]"));
  const CommandResult text = RunNauplius("brackets --at 0,0.5,2");
  ASSERT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("small growth vector (2,3,5)"), std::string::npos) << text.out;
}

// N ≠ 2 legs (docs/model.md §10): the fields and growth vector; the values against finite
// differences are in tests/python (test_brackets_of_n_legs_against_finite_differences).
TEST(BracketsCliTest, ManyLegStatesGiveTheirGrowthVector) {
  const CommandResult r = RunNauplius("brackets --at 0.3,0.7,2.1,4.4,5.0 --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["legs"], 4);
  EXPECT_EQ(doc["rotational_resistance"], 8.0 / 3.0);
  EXPECT_EQ(doc["control_fields"].size(), 4u);
  EXPECT_EQ(doc["growth_vector"], nlohmann::json({4, 7}));
  EXPECT_TRUE(doc["full_rank"].get<bool>());
}

struct BadInput {
  const char* arguments;
  const char* message;
};

class BracketsBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BracketsBadInputTest, ExitsTwoWithOneLineMessage) {
  const CommandResult r = RunNauplius(GetParam().arguments);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BracketsBadInputTest,
    ::testing::Values(BadInput{"brackets --at 0", "expects phi and 1 to 6 leg angles"},
                      BadInput{"brackets --at 0,1,2,3,4,5,6,7", "got 8 values"},
                      BadInput{"brackets --legs 3 --at 0,1", "expected 4 values"},
                      BadInput{"brackets --legs 7 --at 0,1,2", "--legs must be 1 to 6, got 7"},
                      BadInput{"brackets --at 0,abc,2", "'abc' is not a number"},
                      BadInput{"brackets --at 0,nan,2", "'nan' is not a number"},
                      BadInput{"brackets --at 0,1/0,2", "division by zero"},
                      BadInput{"brackets --at 0,1,2 --json /nonexistent/dir/x.json",
                               "folder '/nonexistent/dir' does not exist"},
                      BadInput{"brackets", "--at is required"},
                      BadInput{"brackets --bogus 1", "unknown argument '--bogus'"},
                      BadInput{"frobnicate", "unknown subcommand 'frobnicate'"}),
    [](const ::testing::TestParamInfo<BadInput>& info) {
      return "Case" + std::to_string(info.index);
    });

TEST(CliTest, HelpAndVersion) {
  const CommandResult help = RunNauplius("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("brackets"), std::string::npos);
  const CommandResult version = RunNauplius("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.out.find("nauplius"), std::string::npos);
}

}  // namespace
}  // namespace nauplius::testing
