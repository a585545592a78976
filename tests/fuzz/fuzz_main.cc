// One libFuzzer program per target (scripts/fuzz.sh): NAUPLIUS_FUZZ_TARGET names the entry of
// fuzz_entries.h it feeds.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/fuzz_entries.h"

#ifndef NAUPLIUS_FUZZ_TARGET
#error "NAUPLIUS_FUZZ_TARGET must name a target of fuzz_entries.h"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const nauplius::fuzz::Target* target = [] {
    const auto* found = nauplius::fuzz::FindTarget(NAUPLIUS_FUZZ_TARGET);
    if (!found) {
      std::fprintf(stderr, "unknown fuzz target %s\n", NAUPLIUS_FUZZ_TARGET);
      std::abort();
    }
    return found;
  }();
  target->run(data, size);
  return 0;
}
