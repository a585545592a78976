#include "nauplius/core/background_loop.h"

#include "nauplius/core/thread_pool.h"

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace nauplius::core {

namespace {

// Whether a thread may go to idle priority and come back: leaving SCHED_IDLE needs CAP_SYS_NICE
// or RLIMIT_NICE ≥ 20 (measured: root here may, an ordinary user may not). Without the way
// back, a task still running at idle priority when the loop is finished or abandoned could
// wait behind the process's other threads for seconds (its share of a busy core is ~0.3 %),
// so then nothing is begun early. Probed once, on a throwaway thread.
bool IdleIsReversible() {
#if defined(__linux__)
  static const bool reversible = [] {
    bool ok = false;
    std::thread probe([&ok] {
      sched_param parameters{};
      ok = pthread_setschedparam(pthread_self(), SCHED_IDLE, &parameters) == 0 &&
           pthread_setschedparam(pthread_self(), SCHED_OTHER, &parameters) == 0;
    });
    probe.join();
    return ok;
  }();
  return reversible;
#else
  return false;
#endif
}

void SetIdle(std::thread::native_handle_type thread, bool idle) {
#if defined(__linux__)
  sched_param parameters{};
  pthread_setschedparam(thread, idle ? SCHED_IDLE : SCHED_OTHER, &parameters);
#else
  (void)thread;
  (void)idle;
#endif
}

}  // namespace

BackgroundLoop::BackgroundLoop(int count, std::function<void(int)> task)
    : task_(std::move(task)), count_(count) {
  if (!IdleIsReversible()) return;  // Finish runs every task
  thread_ = std::thread([this] {
    SetIdle(pthread_self(), true);
    try {
      Drain();
    } catch (...) {
      error_ = std::current_exception();
      abandoned_ = true;
    }
  });
}

BackgroundLoop::~BackgroundLoop() {
  if (thread_.joinable()) Abandon();
}

void BackgroundLoop::Drain() {
  while (!abandoned_.load()) {
    const int i = next_.fetch_add(1);
    if (i >= count_) return;
    task_(i);
  }
}

void BackgroundLoop::Finish(int threads) {
  if (thread_.joinable()) SetIdle(thread_.native_handle(), false);
  std::exception_ptr error;
  try {
    ParallelFor(threads, threads, [this](int) { Drain(); });
  } catch (...) {
    error = std::current_exception();
    abandoned_ = true;
  }
  if (thread_.joinable()) thread_.join();
  if (!error) error = error_;
  if (error) std::rethrow_exception(error);
}

void BackgroundLoop::Abandon() {
  abandoned_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace nauplius::core
