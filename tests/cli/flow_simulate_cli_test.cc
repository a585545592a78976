// `nauplius flow` and `nauplius simulate` as users run them (docs/cli.md), against independent
// values: a segment of the reference elastica extremal (scipy DOP853) and docs/model.md §7.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "tests/cli/cli_test_support.h"
#include "tests/core/test_reference.h"

namespace nauplius::testing {
namespace {

std::string Join(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", v[i]);
    if (i) s += ',';
    s += buffer;
  }
  return s;
}

TEST(FlowCliTest, ReproducesReferenceSegmentAndReportsSensitivities) {
  const nlohmann::json ref = LoadReference("extremals.json");
  const auto& elastica = ref["extremals"][4];
  ASSERT_EQ(elastica["name"], "elastica");
  const Eigen::VectorXd node0 = ToVector(elastica["nodes"][0]),
                        node1 = ToVector(elastica["nodes"][1]);
  const CommandResult r = RunNauplius("flow --q0 " + Join(node0.segment(1, 5)) + " --p0 " +
                                      Join(node0.tail(5)) + " --T " + Join(node1.head(1)) +
                                      " --rtol 1e-12 --atol 1e-14 --sensitivities --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  Eigen::VectorXd zT(10);
  zT << ToVector(doc["qT"]), ToVector(doc["pT"]);
  EXPECT_LE((zT - node1.tail(10)).cwiseAbs().maxCoeff(), 1e-8 * (1 + node1.cwiseAbs().maxCoeff()));
  ASSERT_EQ(doc["stm"].size(), 10u);
  ASSERT_EQ(doc["stm"][0].size(), 10u);
  // ∂x(T)/∂x(0) = 1: translation invariance.
  EXPECT_DOUBLE_EQ(doc["stm"][0][0].get<double>(), 1.0);
  EXPECT_LE(doc["H_drift"].get<double>(), 1e-9 * doc["H0"].get<double>());
  EXPECT_NEAR(doc["energy"].get<double>(), 2 * doc["H0"].get<double>() * node1[0], 1e-12);
}

TEST(FlowCliTest, WritesTrajectoryCsv) {
  const std::string path = TempPath("flow.csv");
  const CommandResult r = RunNauplius("flow --q0 0,0,0,1,4 --p0 0.1,0.2,0.3,0.4,0.5 --T pi --csv " +
                                      path + " --samples 10");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2,u1,u2,H");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 11);
}

TEST(FlowCliTest, IntegratorFailureIsReportedWithStatusOne) {
  const CommandResult r = RunNauplius("flow --q0 0,0,0,1,4 --p0 1,2,3,4,5 --T 100 --max-steps 3");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("integration failed"), std::string::npos) << r.err;
}

TEST(SimulateCliTest, TriangleStrokeMatchesPaperExactValues) {
  const CommandResult r =
      RunNauplius("simulate --example triangle --rtol 1e-12 --atol 1e-14 --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_NEAR(doc["net_rotation"].get<double>(), -std::numbers::pi / 6, 1e-10);
  EXPECT_NEAR(doc["energy"].get<double>(), 6 * std::numbers::pi, 1e-12);
  EXPECT_EQ(doc["net_displacement"].size(), 2u);
  EXPECT_EQ(doc["qT"].size(), 5u);
}

TEST(SimulateCliTest, LegFileGivesSameResultAsBuiltInTriangle) {
  const std::string legs = TempPath("legs.csv");
  WriteFile(legs,
            "t,theta1,theta2\n0,0,3.141592653589793\n3.141592653589793,3.141592653589793,"
            "6.283185307179586\n4.71238898038469,0,6.283185307179586\n6.283185307179586,0,"
            "3.141592653589793\n");
  const CommandResult file = RunNauplius("simulate --legs " + legs + " --json -");
  const CommandResult builtin = RunNauplius("simulate --example triangle --json -");
  ASSERT_EQ(file.status, 0) << file.err;
  const auto a = nlohmann::json::parse(file.out), b = nlohmann::json::parse(builtin.out);
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(a["qT"][i].get<double>(), b["qT"][i].get<double>(), 1e-12);
}

struct BadInput {
  std::string arguments;
  std::string message;
};

class FlowSimulateBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(FlowSimulateBadInputTest, ExitsTwoWithOneLineMessage) {
  const CommandResult r = RunNauplius(GetParam().arguments);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
}

std::string LegFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  WriteFile(path, text);
  return path;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FlowSimulateBadInputTest,
    ::testing::Values(
        BadInput{"flow --q0 0,0,0,1,4 --p0 1,2,3,4", "--p0 expects 5 comma-separated numbers"},
        BadInput{"flow --q0 0,0,nan,1,4 --p0 1,2,3,4,5", "'nan' is not a number"},
        BadInput{"flow --q0 0,0,0,1,4 --p0 1,2,3,4,5 --T 0", "--T must be a number in"},
        BadInput{"flow --q0 0,0,0,1,4 --p0 1,2,3,4,5 --T -1", "--T must be a number in"},
        BadInput{"flow --q0 0,0,0,1,4 --p0 1,2,3,4,5 --rtol -1", "--rtol must be a number in"},
        BadInput{"flow --q0 0,0,0,1,4 --p0 1,2,3,4,5 --method rk4", "--method must be"},
        BadInput{"simulate --legs /nonexistent.csv", "cannot read leg file"},
        BadInput{"simulate --legs " + LegFile("bad_header.csv", "time,a,b\n0,1,2\n"),
                 "header must have the columns t,theta1,...,thetaN"},
        BadInput{"simulate --legs " + LegFile("gap.csv", "t,theta1,theta3\n0,0,4\n1,1,4\n"),
                 "column theta3 without theta2"},
        BadInput{
            "simulate --legs " + LegFile("huge.csv", "t,theta1,theta99999999999\n0,0,4\n1,1,4\n"),
            "column theta99999999999 without theta2"},
        BadInput{
            "simulate --legs " +
                LegFile("four_paper.csv", "t,theta1,theta2,theta3,theta4\n0,0,1,2,3\n1,1,2,3,4\n") +
                " --rotational-resistance paper",
            "makes M(alpha) singular for 4 legs"},
        BadInput{"simulate --example triangle --rotational-resistance heavy",
                 "--rotational-resistance must be default, paper, derived or a number"},
        BadInput{"simulate --legs " +
                     LegFile("non_monotone.csv", "t,theta1,theta2\n0,0,4\n1,1,4\n0.5,1,5\n"),
                 "times must increase strictly (row 3)"},
        BadInput{"simulate --legs " + LegFile("not_number.csv", "t,theta1,theta2\n0,0,4\n1,x,4\n"),
                 "line 3: 'x' is not a finite number"},
        BadInput{"simulate --legs " + LegFile("short_row.csv", "t,theta1,theta2\n0,0,4\n1,4\n"),
                 "expected 3 values (t,theta1,theta2), got 2"},
        BadInput{"simulate --example square", "unknown example 'square'"},
        BadInput{"simulate", "give exactly one of --legs"}),
    [](const ::testing::TestParamInfo<BadInput>& info) {
      return "Case" + std::to_string(info.index);
    });

}  // namespace
}  // namespace nauplius::testing
