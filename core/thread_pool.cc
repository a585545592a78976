#include "nauplius/core/thread_pool.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "nauplius/core/errors.h"

namespace nauplius::core {

namespace {

// Workers wait for closures; the pool lives until the process exits (its threads are
// detached from static destruction by being leaked on purpose: joining threads from a
// static destructor deadlocks when exit() is called from a worker).
class ThreadPool {
 public:
  static ThreadPool& Instance() {
    static ThreadPool* pool = new ThreadPool();
    return *pool;
  }

  void EnsureWorkers(int count) {
    std::lock_guard<std::mutex> lock(mutex_);
    while (static_cast<int>(workers_.size()) < count) {
      workers_.emplace_back([this] { Work(); });
      workers_.back().detach();
    }
  }
  int workers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(workers_.size());
  }
  void Submit(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(job));
    }
    ready_.notify_one();
  }

 private:
  void Work() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [this] { return !queue_.empty(); });
        job = std::move(queue_.front());
        queue_.pop_front();
      }
      job();
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::thread> workers_;
};

// The shared state of one ParallelFor. Claims happen under the mutex and check `closed`, so
// once the caller closes the loop no helper can start a task that refers to the caller's
// (soon destroyed) stack.
struct Loop {
  const std::function<void(int)>* task = nullptr;
  const std::function<bool()>* stop = nullptr;
  int count = 0;
  int next = 0;
  int in_flight = 0;
  bool closed = false;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable idle;

  // The next index to run, or −1.
  int Claim() {
    std::lock_guard<std::mutex> lock(mutex);
    if (closed || error || next >= count) return -1;
    if (stop && *stop && (*stop)()) return -1;
    ++in_flight;
    return next++;
  }
  void Finish(std::exception_ptr thrown) {
    std::lock_guard<std::mutex> lock(mutex);
    if (thrown && !error) error = thrown;
    if (--in_flight == 0) idle.notify_all();
  }
  void Run() {
    for (int i = Claim(); i >= 0; i = Claim()) {
      std::exception_ptr thrown;
      try {
        (*task)(i);
      } catch (...) {
        thrown = std::current_exception();
      }
      Finish(thrown);
    }
  }
};

}  // namespace

void ParallelFor(int count, int threads, const std::function<void(int)>& task,
                 const std::function<bool()>& stop) {
  NAUPLIUS_DEMAND(threads >= 1 && threads <= kMaxThreads,
                  "ParallelFor thread count " + std::to_string(threads));
  if (count <= 0) return;
  auto loop = std::make_shared<Loop>();
  loop->task = &task;
  loop->stop = &stop;
  loop->count = count;
  const int helpers = std::min(threads, count) - 1;
  if (helpers > 0) {
    ThreadPool& pool = ThreadPool::Instance();
    pool.EnsureWorkers(helpers);
    for (int h = 0; h < helpers; ++h) pool.Submit([loop] { loop->Run(); });
  }
  loop->Run();
  std::unique_lock<std::mutex> lock(loop->mutex);
  loop->closed = true;
  loop->idle.wait(lock, [&] { return loop->in_flight == 0; });
  if (loop->error) std::rethrow_exception(loop->error);
}

int ChunkCount(int count, int threads) {
  return std::max(0, std::min(count, std::clamp(threads, 1, kMaxThreads)));
}

void ParallelForChunks(int count, int threads,
                       const std::function<void(int chunk, int begin, int end)>& task) {
  const int chunks = ChunkCount(count, threads);
  if (chunks == 0) return;
  ParallelFor(chunks, chunks,
              [&](int c) { task(c, c * count / chunks, (c + 1) * count / chunks); });
}

int PoolWorkers() { return ThreadPool::Instance().workers(); }

}  // namespace nauplius::core
