#include "tests/fuzz/fuzz_entries.h"

#include <stdexcept>
#include <string_view>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/problem/boundary_conditions.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::fuzz {

namespace {

std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `step`; the documented errors are the expected outcome of bad input.
template <typename Step>
void Guarded(Step step) {
  try {
    step();
  } catch (const std::invalid_argument&) {
  } catch (const core::NumericalError&) {
  }
}

void BcText(const std::uint8_t* data, std::size_t size) {
  Guarded([&] {
    const shooting::BoundaryConditions bc = shooting::BoundaryConditions::Parse(Text(data, size));
    (void)bc.System();
  });
}

void ValueExpression(const std::uint8_t* data, std::size_t size) {
  Guarded([&] { (void)shooting::EvaluateExpression(Text(data, size)); });
}

// A short horizon and one segment keep the flow integrations of a q0/p0 guess cheap.
void GuessFile(const std::uint8_t* data, std::size_t size) {
  Guarded([&] {
    shooting::ShootingProblem problem{shooting::BoundaryConditions::Parse("x(T)=0.01, y(T)=0")};
    problem.horizon = 0.05;
    problem.segments = 2;
    (void)shooting::ParseGuess(Text(data, size), "fuzz", problem);
  });
}

void CsvTable(const std::uint8_t* data, std::size_t size) {
  Guarded([&] { (void)shooting::ParseCsv(Text(data, size), "fuzz"); });
}

// A case file as `--case` reads it, then its BC text and horizon as ResolveProblem uses them.
void CaseFile(const std::uint8_t* data, std::size_t size) {
  Guarded([&] {
    const shooting::CaseFile file = shooting::ParseCaseFile(Text(data, size), "fuzz");
    (void)shooting::BoundaryConditions::Parse(file.bc).System();
    if (file.horizon) (void)shooting::EvaluateExpression(*file.horizon);
  });
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {{"bc_text", BcText},
                                              {"value_expression", ValueExpression},
                                              {"guess_file", GuessFile},
                                              {"csv_table", CsvTable},
                                              {"case_file", CaseFile}};
  return targets;
}

const Target* FindTarget(const std::string& name) {
  for (const Target& t : Targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace nauplius::fuzz
