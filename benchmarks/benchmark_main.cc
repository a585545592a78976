// The Google Benchmark programs' main: first the process setting the command-line program and
// the Python module make (core/heap_reuse.h), so library timings are those users get, then
// Google Benchmark's own start-up.
#include <benchmark/benchmark.h>

#include "nauplius/core/heap_reuse.h"

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
