#include "nauplius/core/background_loop.h"

#include "nauplius/core/thread_pool.h"

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace nauplius::core {

namespace {

// Best effort: without the policy the loop still runs, only competing with the caller.
void MakeThisThreadIdle() {
#if defined(__linux__)
  sched_param parameters{};
  pthread_setschedparam(pthread_self(), SCHED_IDLE, &parameters);
#endif
}

// Leaving SCHED_IDLE needs RLIMIT_NICE ≥ 20 unless privileged; when refused, the thread's last
// task runs as soon as the finishing threads leave a core idle.
void MakeNormal(std::thread& thread) {
#if defined(__linux__)
  sched_param parameters{};
  pthread_setschedparam(thread.native_handle(), SCHED_OTHER, &parameters);
#else
  (void)thread;
#endif
}

}  // namespace

BackgroundLoop::BackgroundLoop(int count, std::function<void(int)> task)
    : task_(std::move(task)), count_(count) {
  thread_ = std::thread([this] {
    MakeThisThreadIdle();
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
  MakeNormal(thread_);
  std::exception_ptr error;
  try {
    ParallelFor(threads, threads, [this](int) { Drain(); });
  } catch (...) {
    error = std::current_exception();
    abandoned_ = true;
  }
  thread_.join();
  if (!error) error = error_;
  if (error) std::rethrow_exception(error);
}

void BackgroundLoop::Abandon() {
  abandoned_ = true;
  thread_.join();
}

}  // namespace nauplius::core
