#include "nauplius/core/stop_token.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nauplius::core {

StopToken StopToken::After(double seconds, const std::atomic<bool>* cancel) {
  StopToken token;
  token.state_ = std::make_shared<State>();
  token.state_->external = cancel;
  if (seconds > 0.0 && std::isfinite(seconds)) {
    // Beyond ~292 years a steady_clock duration overflows; such deadlines mean "never".
    constexpr double kLongest = 1e9;
    if (seconds < kLongest) {
      token.state_->deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(seconds));
    }
  }
  return token;
}

StopToken StopToken::WithDeadline(double seconds) const {
  StopToken token = After(seconds);
  token.state_->parent = state_;
  return token;
}

bool StopToken::State::Cancelled() const {
  if (cancelled.load(std::memory_order_relaxed)) return true;
  if (external && external->load(std::memory_order_relaxed)) return true;
  return parent && parent->Cancelled();
}

bool StopToken::State::Stopped() const {
  if (Cancelled()) return true;
  if (deadline != Clock::time_point::max() && Clock::now() >= deadline) return true;
  return parent && parent->Stopped();
}

bool StopToken::stop_requested() const { return state_ && state_->Stopped(); }

const char* StopToken::reason() const {
  if (!state_) return "";
  if (state_->Cancelled()) return "cancelled";
  if (state_->Stopped()) return "deadline";
  return "";
}

void StopToken::Cancel() const {
  if (state_) state_->cancelled = true;
}

double StopToken::seconds_left() const {
  if (!state_) return std::numeric_limits<double>::infinity();
  if (stop_requested()) return 0.0;
  double left = std::numeric_limits<double>::infinity();
  for (const State* s = state_.get(); s; s = s->parent.get()) {
    if (s->deadline != Clock::time_point::max()) {
      left = std::min(left, std::chrono::duration<double>(s->deadline - Clock::now()).count());
    }
  }
  return std::max(left, 0.0);
}

}  // namespace nauplius::core
