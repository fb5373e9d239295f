#pragma once
// Cooperative cancellation of a long step: the loops whose work grows with the input (gating
// T x n pairs, the hypothesis tree, belief propagation, the assignment) call Interrupt::poll()
// once per unit of work; poll() reads the clock every kPollStride calls and, at most every
// kPollPeriod, calls the user's check, which cancels the step by throwing. The Python binding's
// check takes the GIL and calls PyErr_CheckSignals (bindings/interrupt.hpp), so Ctrl-C reaches a
// step within a few milliseconds. A Tracker::step cancelled this way rethrows the check's
// exception and leaves the tracker exactly as it was (pedtrack/runtime/tracker.hpp).
//
// An Interrupt without a check (the default) never calls the clock: poll() is one branch.

#include <chrono>
#include <cstdint>
#include <functional>
#include <utility>

namespace pedtrack {

class Interrupt {
 public:
  /// Calls of poll() between two reads of the clock: a unit of work is at least a few
  /// nanoseconds, so 1024 of them are well under a millisecond.
  static constexpr std::uint32_t kPollStride = 1024;
  /// Least time between two calls of the check (a Python check takes the GIL).
  static constexpr std::chrono::milliseconds kPollPeriod{5};

  Interrupt() = default;
  /// `check` cancels by throwing; it is called from the thread running the step.
  explicit Interrupt(std::function<void()> check) : check_(std::move(check)) {}

  bool active() const noexcept { return static_cast<bool>(check_); }

  /// One unit of work done: now and then, the check.
  void poll() const {
    if (!check_ || ++count_ % kPollStride != 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return;
    next_ = now + kPollPeriod;
    check_();
  }

  /// The check, now (between stages).
  void check_now() const {
    if (check_) check_();
  }

 private:
  std::function<void()> check_;
  mutable std::uint32_t count_ = 0;
  mutable std::chrono::steady_clock::time_point next_{};
};

}  // namespace pedtrack
