// `nauplius atlas` as users run it (docs/cli.md "atlas"): the JSON and files of a small map,
// each point's extremal file re-solved by `shoot --guess` (an independent solve), a resumed
// run that reads its log back, and bad input with one-line messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/cli/cli_test_support.h"

namespace nauplius::testing {
namespace {

const char* kFamily = "--bc 'x(T)=X, y(T)=Y, phi(T)=phi(0), stroke' ";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtlasCliTest, SmallMapWritesItsFilesAndEachExtremalSolvesAgain) {
  const std::string out = TempPath("atlas_small");
  const std::string args =
      std::string("atlas ") + kFamily + "--grid 'X=0.1:0.3:3, Y=0.2:0.3:2' --out " + out;
  const CommandResult r = RunNauplius(args + " --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["status"], "completed");
  EXPECT_TRUE(doc["rotation_reduced"].get<bool>());
  ASSERT_EQ(doc["points"].size(), 6u);
  EXPECT_EQ(doc["axes"][0]["equation"], "x(T)");
  EXPECT_EQ(doc["axes"][1]["equation"], "y(T)");
  EXPECT_EQ(LineCount(ReadText(out + "/atlas.csv")), 7);
  for (const auto& p : doc["points"]) {
    ASSERT_TRUE(p["converged"].get<bool>());
    EXPECT_LT(p["residual"].get<double>(), 1e-9);
    const std::string file = out + "/" + p["extremal_file"].get<std::string>();
    const double x = p["values"][0], y = p["values"][1];
    // The saved extremal as a guess of an ordinary local solve on the point's own problem.
    const CommandResult again =
        RunNauplius("shoot --bc 'x(T)=" + std::to_string(x) + ", y(T)=" + std::to_string(y) +
                    ", phi(T)=phi(0), stroke' --no-second-order --guess " + file + " --json -");
    ASSERT_EQ(again.status, 0) << again.err;
    const double energy = nlohmann::json::parse(again.out)["energy"];
    EXPECT_NEAR(energy, p["energy"].get<double>(), 1e-6 * energy) << file;  // to_string rounds x, y
  }
  // Run again: everything comes from the log, the same map.
  const CommandResult resumed = RunNauplius(args + " --json -");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const auto doc2 = nlohmann::json::parse(resumed.out);
  EXPECT_EQ(doc2["tiles_resumed"], doc["tiles"]);
  EXPECT_EQ(doc2["searches"], 0);
  for (std::size_t k = 0; k < doc["points"].size(); ++k) {
    EXPECT_EQ(doc2["points"][k]["energy"], doc["points"][k]["energy"]) << k;
  }
  // Other settings in the same folder are refused, naming the folder's log.
  const CommandResult other = RunNauplius(std::string("atlas ") + kFamily +
                                          "--grid 'X=0.1:0.3:3, Y=0.2:0.4:2' --out " + out);
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("belongs to another atlas"), std::string::npos) << other.err;
  EXPECT_EQ(LineCount(other.err), 1);
}

TEST(AtlasCliTest, AFileInTheFolderThatIsNotAnAtlasLogIsRefusedAndKept) {
  // docs/guarantees.md, files: an atlas.log the atlas did not write (any text, with or without
  // a final newline) is never taken as a torn log and overwritten.
  for (const std::string& content : {std::string("my notes\nsecond line\n"), std::string("x")}) {
    const std::string out = TempPath("atlas_foreign");
    std::filesystem::create_directories(out);
    { std::ofstream(out + "/atlas.log") << content; }
    const CommandResult r = RunNauplius(std::string("atlas ") + kFamily +
                                        "--grid 'X=0.1:0.3:2, Y=0.2:0.3:2' --out " + out);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("is not an atlas log"), std::string::npos) << r.err;
    EXPECT_EQ(LineCount(r.err), 1) << r.err;
    EXPECT_EQ(ReadText(out + "/atlas.log"), content);
  }
}

TEST(AtlasCliTest, BadInputIsOneLineAndExitTwo) {
  for (const std::string& args : {
           std::string("atlas ") + kFamily,                                    // no --grid
           std::string("atlas ") + kFamily + "--grid 'X=0:1:3'",               // one axis
           std::string("atlas ") + kFamily + "--grid 'X=0:1:3, Z=0:1:3'",      // Z not in --bc
           std::string("atlas ") + kFamily + "--grid 'X=0:1:3, X=0:1:3'",      // twice
           std::string("atlas ") + kFamily + "--grid 'X=0:1:0, Y=0:1:3'",      // count 0
           std::string("atlas ") + kFamily + "--grid 'X=0:1:1002, Y=0:1:3'",   // too many
           std::string("atlas ") + kFamily + "--grid 'X=1:1:3, Y=0:1:3'",      // equal ends
           std::string("atlas ") + kFamily + "--grid 'X=0:1e400:3, Y=0:1:3'",  // not finite
           std::string("atlas ") + kFamily + "--grid 'X=0:1:2.5, Y=0:1:3'",    // not whole
           std::string("atlas --bc 'x(T)=X, y(T)=X, stroke' --grid 'X=0:1:3, Y=0:1:3'"),
           std::string("atlas --bc 'x(T)=X*X, y(T)=Y, stroke' --grid 'X=0:1:3, Y=0:1:3'"),
           std::string("atlas --bc 'x(T)=T, y(T)=Y, stroke' --grid 'T=0:1:3, Y=0:1:3'"),
           std::string("atlas --case elastica --grid 'X=0:1:3, Y=0:1:3'"),
           std::string("atlas ") + kFamily + "--grid 'X=0:1:3, Y=0:1:3' --tile 0",
           std::string("atlas ") + kFamily + "--grid 'X=0:1:3, Y=0:1:3' --out /dev/null/sub",
       }) {
    const CommandResult r = RunNauplius(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(LineCount(r.err), 1) << args << "\n" << r.err;
  }
}

}  // namespace
}  // namespace nauplius::testing
