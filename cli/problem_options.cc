#include "nauplius/cli/problem_options.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "nauplius/cli/command_support.h"

namespace nauplius::cli {

std::string ExamplesDirectory() {
  if (const char* dir = std::getenv("NAUPLIUS_EXAMPLES")) return dir;
  // Relative to the executable, never a path compiled in: <prefix>/bin/nauplius finds
  // <prefix>/share/nauplius/examples; in the build tree the examples are copied next to it.
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (const auto& candidate : {exe.parent_path().parent_path() / "share/nauplius/examples",
                                  exe.parent_path() / "examples"}) {
      if (std::filesystem::is_directory(candidate, error)) return candidate.string();
    }
  }
  return "examples";
}

void AddProblemOptions(CLI::App& command, ProblemOptions& options) {
  command
      .add_option("--case", options.case_name,
                  "Reference problem from examples/ (a, d, i, j, elastica, rotation, ...)")
      ->type_name("NAME");
  command
      .add_option("--bc", options.bc,
                  "Boundary conditions, e.g. \"x(T)=0.1, y(T)=0.1, stroke\" (CLI.md)")
      ->type_name("TEXT");
  command.add_option("--T", options.horizon, "Time horizon (expression; default 2*pi)");
  command.add_flag_function(
      "--box,!--no-box", [&options](std::int64_t count) { options.box = count > 0; },
      "Impose the leg box 0 <= theta1 <= pi <= theta2 <= 2*pi (default: the case's setting, "
      "else off)");
  command.add_option("--nodes", options.segments, "Number of shooting segments K")
      ->default_val(shooting::kDefaultSegments);
}

ResolvedProblem ResolveProblem(const ProblemOptions& options) {
  if (options.case_name.empty() == options.bc.empty()) {
    throw std::invalid_argument("give exactly one of --case NAME and --bc TEXT");
  }
  ResolvedProblem resolved;
  std::string horizon = options.horizon;
  if (!options.case_name.empty()) {
    const std::string path = ExamplesDirectory() + "/" + options.case_name + ".json";
    std::ifstream in(path);
    if (options.case_name.find('/') != std::string::npos || !in) {
      std::vector<std::string> names;  // sorted: directory order is arbitrary
      if (std::filesystem::is_directory(ExamplesDirectory())) {
        for (const auto& entry : std::filesystem::directory_iterator(ExamplesDirectory())) {
          if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
        }
      }
      std::sort(names.begin(), names.end());
      std::string known;
      for (const std::string& name : names) known += (known.empty() ? "" : ", ") + name;
      throw std::invalid_argument("unknown case '" + options.case_name + "' (known: " + known +
                                  ")");
    }
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(in);
      resolved.bc_text = doc.at("bc").get<std::string>();
      if (horizon.empty() && doc.contains("T")) horizon = doc["T"].get<std::string>();
      resolved.box = doc.value("box", false);
      if (doc.contains("paper_energy")) resolved.paper_energy = doc["paper_energy"].get<double>();
      if (doc.contains("peer_energy")) resolved.peer_energy = doc["peer_energy"].get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("case file '" + path + "' is malformed: " + e.what());
    }
    resolved.name = options.case_name;
  } else {
    resolved.bc_text = options.bc;
  }
  if (options.box) resolved.box = *options.box;
  resolved.problem.bc = shooting::BoundaryConditions::Parse(resolved.bc_text);
  resolved.problem.horizon = horizon.empty() ? 2.0 * std::numbers::pi : ParseValue(horizon, "--T");
  if (!(resolved.problem.horizon > 0.0)) throw std::invalid_argument("--T must be positive");
  resolved.problem.segments = options.segments;
  if (options.segments < 1) throw std::invalid_argument("--nodes must be at least 1");
  return resolved;
}

}  // namespace nauplius::cli
