#include "nauplius/shooting/io/problem_spec.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/json_input.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::shooting {

namespace {

std::string KnownCases(const std::string& directory) {
  std::vector<std::string> names;  // sorted: directory order is arbitrary
  std::error_code error;
  if (!directory.empty() && std::filesystem::is_directory(directory, error)) {
    for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
      if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  std::string known;
  for (const std::string& name : names) known += (known.empty() ? "" : ", ") + name;
  return known.empty() ? "none found" : known;
}

bool ValidCaseName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

void ReadCase(const ProblemRequest& request, ProblemSpec& spec, std::string& horizon) {
  const std::string& directory = request.examples_directory;
  const std::string path = directory + "/" + request.case_name + ".json";
  std::error_code error;
  if (!ValidCaseName(request.case_name) || !std::filesystem::is_regular_file(path, error)) {
    throw core::InputError("unknown case '" + request.case_name +
                           "' (known: " + KnownCases(directory) + ")");
  }
  CaseFile file = ParseCaseFile(ReadInputFile(path, "case file"), "case file '" + path + "'");
  spec.bc_text = std::move(file.bc);
  if (horizon.empty() && file.horizon) horizon = *file.horizon;
  spec.box = file.box;
  spec.paper_energy = file.paper_energy;
  spec.peer_energy = file.peer_energy;
  spec.name = request.case_name;
}

}  // namespace

CaseFile ParseCaseFile(const std::string& text, const std::string& origin) {
  const nlohmann::json doc = ParseJsonInput(text, origin);
  if (!doc.is_object()) throw core::InputError(origin + " is malformed: not a JSON object");
  CaseFile file;
  try {
    file.bc = doc.at("bc").get<std::string>();
    if (doc.contains("T")) file.horizon = doc["T"].get<std::string>();
    file.box = doc.value("box", false);
    if (doc.contains("paper_energy")) file.paper_energy = doc["paper_energy"].get<double>();
    if (doc.contains("peer_energy")) file.peer_energy = doc["peer_energy"].get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(origin + " is malformed: " + e.what());
  }
  return file;
}

std::string DefaultExamplesDirectory() {
  if (const char* dir = std::getenv("NAUPLIUS_EXAMPLES"); dir && *dir) return dir;
  // Relative to the executable, never a path compiled in.
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (const auto& candidate : {exe.parent_path().parent_path() / "share/nauplius/examples",
                                  exe.parent_path() / "examples"}) {
      if (std::filesystem::is_directory(candidate, error)) return candidate.string();
    }
  }
  return "";
}

ProblemSpec ResolveProblem(const ProblemRequest& request) {
  if (request.case_name.empty() == request.bc.empty()) {
    throw core::InputError("give exactly one of --case NAME and --bc TEXT");
  }
  ProblemSpec spec;
  std::string horizon = request.horizon.value_or("");
  if (request.horizon && request.horizon->find_first_not_of(" \t") == std::string::npos) {
    throw core::InputError("--T: empty value");
  }
  if (!request.case_name.empty()) {
    ReadCase(request, spec, horizon);
  } else {
    spec.bc_text = request.bc;
  }
  if (request.box) spec.box = *request.box;
  spec.problem.bc = BoundaryConditions::Parse(spec.bc_text);
  try {
    spec.problem.horizon = horizon.empty() ? 2.0 * std::numbers::pi : EvaluateExpression(horizon);
  } catch (const core::InputError& e) {
    throw core::InputError(std::string("--T: ") + e.what());
  }
  spec.problem.segments = request.segments;
  spec.problem.Validate();
  return spec;
}

}  // namespace nauplius::shooting
