// The fuzzed entry points (docs/guarantees.md: bad input is an error, never a crash): each
// takes arbitrary bytes, and may only return or throw std::invalid_argument (core::InputError)
// or core::NumericalError. Used by the libFuzzer programs (fuzz_main.cc, scripts/fuzz.sh) and
// by the regression test that replays the corpus and every crash found (fuzz_replay_test.cc).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace nauplius::fuzz {

struct Target {
  const char* name;  // also the folder of its corpus: tests/fuzz/corpus/<name>
  void (*run)(const std::uint8_t* data, std::size_t size);
};

// bc_text, value_expression, guess_file, csv_table, case_file.
const std::vector<Target>& Targets();
const Target* FindTarget(const std::string& name);

}  // namespace nauplius::fuzz
