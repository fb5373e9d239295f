#pragma once
// Python threads may share one bound object (a Tracker, a MultiTracker). Its methods release
// the GIL while the engine works, so the GIL alone does not serialise them: each such object is
// bound as Locked<T>, a value with its own mutex, and every method that touches the value runs
// through with_lock(), which releases the GIL first and then takes the mutex. That order matters:
// a thread that waits for the mutex never holds the GIL, so the thread holding the mutex can
// always take the GIL back when it returns (no deadlock). Calls from several Python threads on one
// object are therefore serialised: each gives the result of some serial order of the calls.
#include <pybind11/pybind11.h>

#include <mutex>
#include <utility>

namespace pedtrack::bindings {

template <typename T>
struct Locked {
  template <typename... Args>
  explicit Locked(Args&&... args) : value(std::forward<Args>(args)...) {}
  Locked(const Locked&) = delete;
  Locked& operator=(const Locked&) = delete;
  T value;
  mutable std::mutex mutex;
};

/// f(value) with the GIL released and the mutex held; returns what f returns. The mutex is
/// released before the GIL is taken back (destruction in reverse order).
template <typename T, typename F>
decltype(auto) with_lock(Locked<T>& locked, F&& f) {
  pybind11::gil_scoped_release release;
  std::lock_guard<std::mutex> guard(locked.mutex);
  return f(locked.value);
}

template <typename T, typename F>
decltype(auto) with_lock(const Locked<T>& locked, F&& f) {
  pybind11::gil_scoped_release release;
  std::lock_guard<std::mutex> guard(locked.mutex);
  return f(locked.value);
}

}  // namespace pedtrack::bindings
