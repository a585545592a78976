// `nauplius shoot` as users run it (docs/cli.md): local solves from JSON and CSV guesses, the JSON
// contract, round trips, trajectory and plot output, and every bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_test_support.h"
#include "tests/shooting/reference_extremals.h"

namespace nauplius::testing {
namespace {

// A guess file from a reference extremal perturbed by 1e-3: JSON with nodes, or CSV.
std::string GuessFile(const std::string& name, bool csv) {
  const ReferenceExtremal r = FindReference(name);
  shooting::Nodes nodes(10, static_cast<Eigen::Index>(r.states.size()));
  for (std::size_t k = 0; k < r.states.size(); ++k) nodes.col(Eigen::Index(k)) = r.states[k];
  Perturb(nodes, 1e-3, 5);
  const std::string path = TempPath(name + (csv ? "_guess.csv" : "_guess.json"));
  std::ofstream out(path);
  out.precision(17);
  if (csv) {
    out << "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2\n";
    for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
      out << r.times[std::size_t(k)];
      for (int i = 0; i < 10; ++i) out << ',' << nodes(i, k);
      out << '\n';
    }
  } else {
    nlohmann::json doc;
    for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
      nlohmann::json node = {r.times[std::size_t(k)]};
      for (int i = 0; i < 10; ++i) node.push_back(nodes(i, k));
      doc["nodes"].push_back(node);
    }
    out << doc.dump();
  }
  return path;
}

TEST(ShootCliTest, ElasticaFromJsonGuessFollowsContract) {
  const CommandResult r =
      RunNauplius("shoot --case elastica --guess " + GuessFile("elastica", false) + " --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  for (const char* key : {"converged", "energy", "residual", "H_drift", "box_violation", "q0", "qT",
                          "p0", "T", "bc", "nodes", "extremals"}) {
    EXPECT_TRUE(doc.contains(key)) << key;
  }
  EXPECT_TRUE(doc["converged"].get<bool>());
  // Independent value: the prototype's 45.12655331076872 (tests/data/reference).
  EXPECT_NEAR(doc["energy"].get<double>(), 45.12655331076872, 1e-8 * 45.13);
  EXPECT_LE(doc["residual"].get<double>(), 1e-8);
  EXPECT_EQ(doc["box_violation"].get<double>(), 0.0);
  EXPECT_EQ(doc["nodes"].size(), 11u);     // the guess's own K = 10 nodes (an equal grid)
  EXPECT_EQ(doc["nodes"][0].size(), 11u);  // [t, z1..z10]
  ASSERT_EQ(doc["extremals"].size(), 1u);
  EXPECT_EQ(doc["extremals"][0]["energy"], doc["energy"]);
}

TEST(ShootCliTest, GuessNodesOnAnEqualGridAreKeptUnlessNodesAreGiven) {
  // Without --nodes the guess's own equal grid is solved on; --nodes re-fits it onto K nodes.
  // Either way the same extremal (the prototype's value, tests/data/reference).
  const std::string guess = GuessFile("elastica", false);
  for (const auto& [extra, nodes] : {std::pair{"", 11u}, std::pair{" --nodes 20", 21u}}) {
    const CommandResult r = RunNauplius("shoot --case elastica --no-second-order --guess " + guess +
                                        extra + " --json -");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto doc = nlohmann::json::parse(r.out);
    EXPECT_EQ(doc["nodes"].size(), nodes) << extra;
    EXPECT_EQ(doc["solve"]["segments"].get<unsigned>() + 1, nodes) << extra;
    EXPECT_NEAR(doc["energy"].get<double>(), 45.12655331076872, 1e-8 * 45.13) << extra;
  }
}

TEST(ShootCliTest, OutputIsAValidGuessAndCsvGuessWorks) {
  const std::string first = TempPath("a_result.json");
  ASSERT_EQ(
      RunNauplius("shoot --case a --guess " + GuessFile("a", true) + " --json " + first).status, 0);
  const CommandResult again = RunNauplius("shoot --case a --guess " + first + " --json -");
  ASSERT_EQ(again.status, 0) << again.err;
  const auto doc = nlohmann::json::parse(again.out);
  EXPECT_LE(doc["solve"]["iterations"].get<int>(), 2);
  EXPECT_NEAR(doc["energy"].get<double>(), 3.8682558217035337, 1e-8 * 3.87);
  // A result with only q0, p0 (single-shooting guess) for an easy problem.
  const std::string minimal = TempPath("j_minimal.json");
  nlohmann::json j = nlohmann::json::parse(
      RunNauplius("shoot --case j --guess " + GuessFile("j", false) + " --json -").out);
  WriteFile(minimal, nlohmann::json({{"q0", j["q0"]}, {"p0", j["p0"]}}).dump());
  EXPECT_EQ(RunNauplius("shoot --case j --guess " + minimal).status, 0);
}

TEST(ShootCliTest, WritesTrajectoryCsvAndPlot) {
  const std::string csv = TempPath("j.csv"), png = TempPath("j.png");
  const CommandResult r = RunNauplius("shoot --case j --guess " + GuessFile("j", false) +
                                      " --csv " + csv + " --plot " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("converged: energy 0.3193739"), std::string::npos) << r.out;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2,u1,u2,arc");
  std::ifstream image(png, std::ios::binary);
  char magic[4] = {};
  image.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(ShootCliTest, NotConvergedExitsOne) {
  const CommandResult r = RunNauplius(
      "shoot --case elastica --nodes 2 --max-iterations 2 --guess " + GuessFile("elastica", false));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("NOT converged"), std::string::npos) << r.out;
}

struct BadInput {
  std::string arguments;
  std::string message;
};

class ShootBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(ShootBadInputTest, ExitsTwoWithOneLineMessage) {
  const CommandResult r = RunNauplius(GetParam().arguments);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
}

std::string Written(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  WriteFile(path, text);
  return path;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ShootBadInputTest,
    ::testing::Values(
        BadInput{"shoot --bc 'x(T)0.1' --guess x", "is not an equation"},
        BadInput{"shoot --bc 'w(T)=1' --guess x", "unknown component 'w'"},
        BadInput{"shoot --bc 'phi(T)=1, phi(T)=1' --guess x", "duplicate equations for phi"},
        BadInput{"shoot --bc 'phi(T)=1, phi(T)=2' --guess x", "contradictory equations for phi"},
        BadInput{"shoot --bc 'phi(0)=0, phi(T)=1, phi(T)=phi(0)+1' --guess x",
                 "too many equations"},
        BadInput{"shoot --case a --T 0 --guess x", "--T must be a number in"},
        BadInput{"shoot --case a --T -2 --guess x", "--T must be a number in"},
        BadInput{"shoot --case a --guess /nonexistent/guess.json", "cannot read guess file"},
        BadInput{"shoot --case a --guess " + Written("broken.json", "{\"nodes\": [1, 2"),
                 "is not valid JSON"},
        BadInput{"shoot --case a --guess " + Written("nokeys.json", "{\"x\": 1}"),
                 "needs 'q0' and 'p0'"},
        BadInput{"shoot --case a --guess " +
                     Written("short.json", "{\"q0\": [0,0,0], \"p0\": [1,2,3,4,5]}"),
                 "q0 must be an array of 5 numbers"},
        BadInput{"shoot --case a --guess " + Written("header.csv", "t,x\n0,1\n"),
                 "header must have the columns"},
        BadInput{
            "shoot --case a --guess " +
                Written(
                    "late.csv",
                    "t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2\n1,0,0,0,1,4,0,0,0,0,0\n"),
            "must start at t = 0"},
        BadInput{"shoot --case nosuchcase --guess x", "unknown case 'nosuchcase'"},
        BadInput{"shoot --case a --bc 'x(T)=1' --guess x",
                 "exactly one of --case NAME and --bc TEXT"},
        BadInput{"shoot --guess x", "exactly one of --case NAME and --bc TEXT"},
        BadInput{"shoot --case a --nodes 0 --guess x", "--nodes must be between 1 and"},
        BadInput{"shoot --case j --guess " + GuessFile("j", false) + " --plot out.gif",
                 "must end in .png or .svg or .pdf"}),
    [](const ::testing::TestParamInfo<BadInput>& info) {
      return "Case" + std::to_string(info.index);
    });

}  // namespace
}  // namespace nauplius::testing

namespace nauplius::testing {
namespace {

TEST(ShootCliTest, PlotsAPdfWhole) {
  // docs/cli.md: --plot takes .png, .svg and .pdf (as the Python figures do); written whole.
  const std::string pdf = TempPath("j.pdf");
  const CommandResult r =
      RunNauplius("shoot --case j --guess " + GuessFile("j", false) + " --plot " + pdf);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(pdf, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.rfind("%PDF-", 0), 0u);
  EXPECT_NE(bytes.find("%%EOF", bytes.size() - 64), std::string::npos);
}

TEST(ShootCliTest, ColdStartFindsElasticaAndListsDistinctExtremals) {
  const std::string png = TempPath("elastica.png");
  const CommandResult r = RunNauplius("shoot --case elastica --plot " + png + " --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_TRUE(doc["converged"].get<bool>());
  EXPECT_LE(doc["energy"].get<double>(), 45.2);  // issue target; peers 45.1266
  ASSERT_GE(doc["extremals"].size(), 1u);
  for (std::size_t i = 1; i < doc["extremals"].size(); ++i) {
    EXPECT_LE(doc["extremals"][i - 1]["energy"].get<double>(),
              doc["extremals"][i]["energy"].get<double>());
  }
  // The search reports what it did: candidates tried (within the default budget of 128), why
  // it stopped, and where the best extremal came from.
  EXPECT_GE(doc["search"]["starts"].get<int>(), 8);
  EXPECT_LE(doc["search"]["starts"].get<int>(), 128);
  // Why it stopped names the rule (docs/methods.md §M6), where the best came from one stage.
  const std::string stop = doc["search"]["stop_reason"].get<std::string>();
  EXPECT_TRUE(stop.find("no lower extremal") != std::string::npos ||
              stop.find("budget") != std::string::npos)
      << stop;
  // The typed stop (docs/json.md "search"): the same outcome as the message.
  const std::string kind = doc["search"]["stop"].get<std::string>();
  EXPECT_EQ(kind, stop.find("budget") != std::string::npos ? "budget_spent" : "no_improvement");
  const std::string stage = doc["search"]["best_origin"]["stage"].get<std::string>();
  EXPECT_TRUE(stage == "direct" || stage == "random costate" || stage == "near-symmetric" ||
              stage == "target homotopy" || stage == "box")
      << stage;
  // A whole PNG: the signature, a plausible size, and the IEND chunk at the end.
  std::ifstream image(png, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(image)),
                          std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 10000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
}

TEST(ShootCliTest, SearchOptionsAreValidated) {
  for (const auto& [arguments, message] :
       {std::pair{"shoot --case a --starts 0", "--starts must be between 1 and"},
        std::pair{"shoot --case a --max-seconds -1", "--max-seconds must be a number >= 0"},
        std::pair{"shoot --case a --energy-window -0.5", "--energy-window must be a number >= 0"},
        std::pair{"shoot --case a --threads 0", "--threads must be between 1 and"},
        std::pair{"shoot --case a --shoot-best 0", "--shoot-best must be between 1 and"}}) {
    const CommandResult r = RunNauplius(arguments);
    EXPECT_EQ(r.status, 2) << arguments;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(LineCount(r.err), 1);
  }
}

}  // namespace
}  // namespace nauplius::testing
