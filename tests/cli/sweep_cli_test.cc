// `nauplius sweep` as users run it (docs/cli.md): the JSON contract on the rotation problem
// (closed form E = 9v²/(4π), docs/model.md §8), CSV and plot output, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "tests/cli/cli_test_support.h"

namespace nauplius::testing {
namespace {

TEST(SweepCliTest, RotationSweepFollowsContract) {
  const std::string csv = TempPath("sweep.csv"), png = TempPath("sweep.png");
  const CommandResult r = RunNauplius(
      "sweep --bc 'phi(0)=0, phi(T)=0' --vary 'phi(T)' --from 0 --to pi --steps 8 --probe-every 0 "
      "--csv " +
      csv + " --plot " + png + " --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["vary"], "phi(T)");
  EXPECT_TRUE(doc["completed"].get<bool>());
  ASSERT_GE(doc["points"].size(), 9u);
  for (const auto& p : doc["points"]) {
    for (const char* key :
         {"value", "converged", "energy", "residual", "box_violation", "q0", "p0"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
    const double v = p["value"];
    EXPECT_NEAR(p["energy"].get<double>(), 9 * v * v / (4 * std::numbers::pi), 1e-8 * (1 + v * v));
  }
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "value,energy,residual,box_violation,converged,x_0,y_0,phi_0,theta1_0,theta2_0,px_0,"
            "py_0,pphi_0,ptheta1_0,ptheta2_0");  // docs/cli.md: theta1_0, not theta10
  EXPECT_TRUE(std::ifstream(png).good());
}

TEST(SweepCliTest, BadInputExitsTwo) {
  for (const auto& [arguments, message] :
       {std::pair{"sweep --bc 'x(T)=1' --vary 'y(T)' --from 0 --to 1",
                  "no boundary equation with left side 'y(T)'"},
        std::pair{"sweep --bc 'x(T)=1' --vary 'x(T)' --from 1 --to 1",
                  "--from and --to must differ"},
        std::pair{"sweep --bc 'x(T)=1' --vary 'x(T)' --from 0 --to 1 --steps 0",
                  "--steps must be between 1 and"},
        std::pair{"sweep --bc 'x(T)=1' --vary 'x(T)' --from 0 --to 1 --continuation spline",
                  "--continuation must be"},
        std::pair{"sweep --bc 'x(T)=1' --from 0 --to 1", "--vary LHS is required"},
        std::pair{"sweep --bc 'x(T)=1' --vary 'x(T)' --from 0 --to abc", "'abc' is not a number"},
        std::pair{
            "sweep --bc 'x(T)=1' --vary 'x(T)' --from 0 --to 1 --from-solution /nonexistent.json",
            "cannot read guess file"}}) {
    const CommandResult r = RunNauplius(arguments);
    EXPECT_EQ(r.status, 2) << arguments << " → " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(LineCount(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace nauplius::testing
