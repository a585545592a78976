// What a user asks to solve (docs/cli.md "Problems"): a case file (examples/NAME.json: the
// paper's reference problems) or a boundary-condition text, with the horizon, the leg box and
// the number of shooting segments. Shared by the command line and the Python module.
#pragma once

#include <optional>
#include <string>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

struct ProblemSpec {
  ShootingProblem problem;
  bool box = false;
  std::string name;                                 // case name, or empty
  std::string bc_text;                              // as given
  std::optional<double> paper_energy, peer_energy;  // from a case file, for information
};

struct ProblemRequest {
  std::string case_name;  // exactly one of case_name and bc
  std::string bc;
  std::optional<std::string> horizon;  // expression; default: the case's T, else 2π
  std::optional<bool> box;             // default: the case's setting, else off
  int segments = kDefaultSegments;
  std::string examples_directory;  // where case files live
};

// The fields of a case file: a JSON object with "bc" (BC text), optional "T" (an expression),
// "box" (bool), "paper_energy" and "peer_energy" (numbers); other keys ("name",
// "description") are ignored. Throws core::InputError naming `origin`: not JSON, not an
// object, "bc" missing, a field of the wrong type.
struct CaseFile {
  std::string bc;
  std::optional<std::string> horizon;
  bool box = false;
  std::optional<double> paper_energy, peer_energy;
};
CaseFile ParseCaseFile(const std::string& text, const std::string& origin);

// Throws core::InputError: neither or both of case and bc, an unknown case (listing the known
// ones), a malformed case file, bad BC text, a bad horizon or segment count.
ProblemSpec ResolveProblem(const ProblemRequest& request);

// The folder of the case files: $NAUPLIUS_EXAMPLES, else share/nauplius/examples next to the
// installed executable, else examples/ next to the build tree's executable; "" if none exists.
std::string DefaultExamplesDirectory();

}  // namespace nauplius::shooting
