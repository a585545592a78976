// A deadline and a cancellation request shared by every part of one run (docs/guarantees.md,
// "Deadlines"): the global search, each local solve, each integration and the continuation
// poll it, so `--max-seconds` and Ctrl-C stop the whole run within one right-hand-side
// evaluation instead of at the next stage boundary.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>

namespace nauplius::core {

class StopToken {
 public:
  using Clock = std::chrono::steady_clock;

  // Never stops.
  StopToken() = default;

  // Stops `seconds` from now (seconds > 0 and finite; 0 or infinity: never), and whenever
  // *cancel becomes true (cancel may be null; it must outlive the token's copies).
  static StopToken After(double seconds, const std::atomic<bool>* cancel = nullptr);
  // A token that stops when this one does or `seconds` from now, whichever comes first.
  StopToken WithDeadline(double seconds) const;

  // True once the deadline has passed or cancellation was requested. Cheap enough for an
  // ODE right-hand side (one atomic load and one clock read).
  bool stop_requested() const;
  // Why it stopped: "deadline" or "cancelled" (empty while running).
  const char* reason() const;
  // Requests cancellation of every copy of this token.
  void Cancel() const;

  bool active() const { return state_ != nullptr; }
  // Seconds left (infinity without a deadline, 0 once stopped).
  double seconds_left() const;

 private:
  struct State {
    Clock::time_point deadline = Clock::time_point::max();
    std::atomic<bool> cancelled{false};
    const std::atomic<bool>* external = nullptr;
    std::shared_ptr<const State> parent;
    bool Stopped() const;
    bool Cancelled() const;
  };
  std::shared_ptr<State> state_;
};

}  // namespace nauplius::core
