#pragma once
// Ctrl-C inside a long C++ call: an Interrupt (pedtrack/interrupt.hpp) whose check takes the GIL
// and asks Python whether a signal is pending (PyErr_CheckSignals runs the handlers; the default
// SIGINT handler sets KeyboardInterrupt). A pending exception is thrown as error_already_set,
// which cancels the step (the tracker is left as it was) and reaches Python as that exception.
// Use it from code that has released the GIL.
//
// The check runs at most once per kShortCall: a call younger than that, or a check that follows
// the previous one more closely, returns at once. Taking the GIL back costs more than a short
// step itself, and a signal that arrived meanwhile is handled by Python as soon as the call
// returns (the call completes; its result is dropped, as for a signal that arrives just after
// it). So a short step pays one clock read, and a long call (a slow step, a whole sequence)
// still sees Ctrl-C within kShortCall plus Interrupt::kPollPeriod.
#include <pybind11/pybind11.h>

#include <chrono>

#include "pedtrack/interrupt.hpp"

namespace pedtrack::bindings {

/// Least time from the start of a call, and between two checks, before the GIL is taken.
inline constexpr std::chrono::milliseconds kShortCall{1};

inline Interrupt python_interrupt() {
  return Interrupt([due = std::chrono::steady_clock::now() + kShortCall]() mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now < due) return;
    due = now + kShortCall;
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
  });
}

}  // namespace pedtrack::bindings
