// Independent tasks begun early on idle cores: one thread at idle priority (SCHED_IDLE on
// Linux — it runs only on a core nothing else wants) works through tasks 0..count−1 while the
// caller does something else (only where the thread may return to normal priority: otherwise
// nothing is begun early); later the caller either finishes the loop at full speed (the
// tasks not yet begun on `threads` threads through core::ParallelFor, then waits for all) or
// abandons it (no further task begins; the one running is waited for — the caller cancels its
// own stop token first to cut it short). Each task runs exactly once, so outcomes written to
// caller-owned slots do not depend on which thread ran them or when (docs/methods.md,
// "Threads"). Used by the global search to solve the next batch's direct problems while a
// batch's starts are shot.
#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <thread>

namespace nauplius::core {

class BackgroundLoop {
 public:
  BackgroundLoop(int count, std::function<void(int)> task);
  BackgroundLoop(const BackgroundLoop&) = delete;
  BackgroundLoop& operator=(const BackgroundLoop&) = delete;
  ~BackgroundLoop();  // abandons an unfinished loop

  // Runs every task not yet begun on up to `threads` threads (1 ≤ threads ≤ kMaxThreads, the
  // caller's included) and waits for all; rethrows the first exception a task threw.
  void Finish(int threads);
  // No further task begins; waits for the running one. Exceptions are dropped.
  void Abandon();

 private:
  void Drain();  // takes and runs tasks until none is left or the loop is abandoned

  std::function<void(int)> task_;
  int count_;
  std::atomic<int> next_{0};
  std::atomic<bool> abandoned_{false};
  std::exception_ptr error_;  // the background thread's, read after it is joined
  std::thread thread_;
};

}  // namespace nauplius::core
