// Case files (docs/cli.md, "Problems"): every shipped example parses to the fields its JSON
// holds (read here with the JSON library directly), and malformed files are refused with an
// error naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "nauplius/shooting/io/problem_spec.h"

namespace nauplius::shooting {
namespace {

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(CaseFileTest, EveryShippedExampleParsesToItsFields) {
  int cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(NAUPLIUS_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const std::string text = Read(entry.path());
    const nlohmann::json doc = nlohmann::json::parse(text);
    const CaseFile file = ParseCaseFile(text, entry.path().string());
    EXPECT_EQ(file.bc, doc["bc"].get<std::string>());
    EXPECT_EQ(file.box, doc.value("box", false));
    EXPECT_EQ(file.horizon.has_value(), doc.contains("T"));
    EXPECT_EQ(file.paper_energy.has_value(), doc.contains("paper_energy"));
    // And it resolves to a valid problem by name, as `--case` does.
    ProblemRequest request;
    request.case_name = entry.path().stem().string();
    request.examples_directory = NAUPLIUS_EXAMPLES_DIR;
    EXPECT_NO_THROW(ResolveProblem(request)) << entry.path();
    ++cases;
  }
  EXPECT_GE(cases, 6);
}

TEST(CaseFileTest, MalformedFilesAreRefusedNamingTheFile) {
  const auto refused = [](const std::string& text, const std::string& reason) {
    try {
      ParseCaseFile(text, "case file 'x.json'");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("case file 'x.json'"), std::string::npos) << message;
      EXPECT_NE(message.find(reason), std::string::npos) << message;
    }
  };
  refused("[1, 2]", "not a JSON object");
  refused("42", "not a JSON object");
  refused("{\"T\": \"pi\"}", "malformed");                         // no "bc"
  refused("{\"bc\": 1}", "malformed");                             // bc not text
  refused("{\"bc\": \"x(T)=1\", \"T\": 3}", "malformed");          // T must be an expression text
  refused("{\"bc\": \"x(T)=1\", \"box\": \"yes\"}", "malformed");  // box not a bool
  refused("{\"bc\": \"x(T)=1\"", "not valid JSON");
  // A byte-order mark is skipped, as for guess files.
  EXPECT_EQ(ParseCaseFile("\xEF\xBB\xBF{\"bc\": \"x(T)=1\"}", "c").bc, "x(T)=1");
}

TEST(CaseFileTest, AMalformedCaseInTheExamplesFolderIsAnInputError) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("nauplius_case_test." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "broken.json") << "[\"bc\", \"x(T)=1\"]";
  ProblemRequest request;
  request.case_name = "broken";
  request.examples_directory = dir.string();
  EXPECT_THROW(ResolveProblem(request), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace nauplius::shooting
