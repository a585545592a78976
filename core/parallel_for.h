// A minimal parallel loop for independent tasks whose results go to caller-owned slots, so
// the outcome never depends on scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace nauplius::shooting {

// Runs task(i) for i = 0..count−1 on `threads` workers (the caller's thread is one of them);
// stops handing out new tasks once stop() is true.
template <typename Task, typename Stop>
void ParallelFor(int count, int threads, Task&& task, Stop&& stop) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (;;) {
      const int i = next++;
      if (i >= count || stop()) return;
      task(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, std::min(threads, count)); ++t) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();
}

template <typename Task>
void ParallelFor(int count, int threads, Task&& task) {
  ParallelFor(count, threads, std::forward<Task>(task), [] { return false; });
}

}  // namespace nauplius::shooting
