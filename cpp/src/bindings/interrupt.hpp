#pragma once
// Ctrl-C inside a long C++ call: an Interrupt (pedtrack/interrupt.hpp) whose check takes the GIL
// and asks Python whether a signal is pending (PyErr_CheckSignals runs the handlers; the default
// SIGINT handler sets KeyboardInterrupt). A pending exception is thrown as error_already_set,
// which cancels the step (the tracker is left as it was) and reaches Python as that exception.
// Use it from code that has released the GIL.
#include <pybind11/pybind11.h>

#include "pedtrack/interrupt.hpp"

namespace pedtrack::bindings {

inline Interrupt python_interrupt() {
  return Interrupt([] {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
  });
}

}  // namespace pedtrack::bindings
