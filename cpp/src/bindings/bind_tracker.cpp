// Bindings of pedtrack/runtime/tracker.hpp and pedtrack/frame.hpp (the configs are in
// bind_config.cpp).
//
// step() takes NumPy arrays: boxes (N, 4) float64 (x1, y1, x2, y2) pixels, scores (N,),
// optional embeddings (N, D), optional positions (N, 2), optional timestamp [s]. float64
// C-contiguous arrays are viewed without a copy; anything else is converted once.
// FrameResult's ids, hits and the other integer arrays are new NumPy arrays (one copy of K rows
// each); its float arrays are read-only views that keep the FrameResult alive.
// Tracker and MultiTracker are bound as Locked<T> (locked.hpp): Python threads may share one,
// and their calls are serialised by its mutex, taken after the GIL is released.
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "affine_arg.hpp"
#include "common.hpp"
#include "locked.hpp"
#include "pedtrack/runtime/multi_tracker.hpp"
#include "interrupt.hpp"
#include "pedtrack/runtime/tracker.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::Locked;
using pedtrack::bindings::to_array;
using pedtrack::bindings::with_lock;

namespace {

py::array_t<bool> to_bool_array(const std::vector<std::uint8_t>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto* data = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) data[i] = v[i] != 0;
  return out;
}

/// A bound Tracker: the engine behind its lock (locked.hpp), and the FrameResult object that its
/// last step() returned, which the next step() fills again when nothing else holds it
/// (reusable()). Both fields are read and written with the GIL held only.
struct LockedTracker : Locked<Tracker> {
  using Locked<Tracker>::Locked;
  py::object last_result;             ///< the last step()'s FrameResult object, or null
  FrameResult* last_value = nullptr;  ///< its C++ value (owned by the object's holder)
};
using LockedMultiTracker = Locked<MultiTracker>;

/// Tracker::load_state of a Python bytes object (parsed with the GIL released).
std::unique_ptr<LockedTracker> load_tracker(const py::bytes& data) {
  const std::string_view bytes = data;  // a view of the bytes object, kept alive by the caller
  py::gil_scoped_release release;
  return std::make_unique<LockedTracker>(Tracker::load_state(bytes));
}

/// MultiTracker::load_state of a Python bytes object (parsed with the GIL released).
std::unique_ptr<LockedMultiTracker> load_multi_tracker(const py::bytes& data, std::size_t threads) {
  const std::string_view bytes = data;  // a view of the bytes object, kept alive by the caller
  py::gil_scoped_release release;
  // MultiTracker does not move (its pool's threads point at it): built in place from the streams.
  return std::make_unique<LockedMultiTracker>(MultiTracker::load_streams(bytes), threads);
}

/// Zero-row inputs for absent optional arrays (no allocation).
const RowMatrixXd& no_rows(Eigen::Index cols) {
  static const RowMatrixXd none(0, 0);
  static const RowMatrixXd no_boxes(0, 4);
  return cols == 4 ? no_boxes : none;
}

/// The FrameView of one frame's arrays (views, no copies), with the shape checks that exist only
/// at the NumPy boundary (MultiTracker.step prefixes their messages with the stream).
FrameView frame_view(const DoubleArray& boxes, const DoubleArray& scores,
                     const DoubleArray* embeddings, const DoubleArray* positions,
                     std::optional<double> timestamp,
                     const DoubleArray* position_covariances = nullptr) {
  const bool flat_empty = boxes.ndim() == 1 && boxes.shape(0) == 0;
  PEDTRACK_CHECK(boxes.ndim() == 2 || flat_empty,
                 "boxes must have shape (N, 4), got an array with ", boxes.ndim(), " dimensions");
  PEDTRACK_CHECK(scores.ndim() == 1, "scores must have shape (N,), got an array with ",
                 scores.ndim(), " dimensions");
  auto view_of = [&](const DoubleArray* a, const char* name) {
    if (a == nullptr) return Eigen::Ref<const RowMatrixXd>(no_rows(0));
    PEDTRACK_CHECK(a->ndim() == 2, name, " must be a 2-D array, got an array with ",
                   a->ndim(), " dimensions");
    return Eigen::Ref<const RowMatrixXd>(as_matrix(*a));
  };
  // (N, 2, 2) C-contiguous float64 is row i = (c00, c01, c10, c11): viewed as N x 4, no copy.
  const auto covariances = [&]() -> Eigen::Ref<const RowMatrixXd> {
    if (position_covariances == nullptr) return no_rows(0);
    const auto& c = *position_covariances;
    PEDTRACK_CHECK(c.ndim() == 3 && c.shape(1) == 2 && c.shape(2) == 2,
                   "position_covariances must have shape (N, 2, 2)");
    return Eigen::Map<const RowMatrixXd>(c.data(), static_cast<Eigen::Index>(c.shape(0)), 4);
  };
  return FrameView{flat_empty ? Eigen::Ref<const RowMatrixXd>(no_rows(4))
                              : Eigen::Ref<const RowMatrixXd>(as_matrix(boxes)),
                   as_vector(scores), view_of(embeddings, "embeddings"),
                   view_of(positions, "positions"), timestamp, covariances()};
}

template <typename T>
const T* optional_ptr(const std::optional<T>& o) {
  return o ? &*o : nullptr;
}

/// A list item as a float64 array; InvalidArgument naming the stream and argument otherwise.
DoubleArray array_item(const py::handle& item, std::size_t i, const char* name) {
  try {
    return py::cast<DoubleArray>(item);
  } catch (const py::cast_error&) {
  } catch (const py::error_already_set& e) {  // NumPy's conversion failed (its message kept)
    throw InvalidArgument(detail::concat("stream ", i, ": ", name, " must be a float64 array, got ",
                                         std::string(py::str(py::type::of(item).attr("__name__"))),
                                         " (", e.what(), ")"));
  }
  throw InvalidArgument(detail::concat("stream ", i, ": ", name, " must be a float64 array, got ",
                                       std::string(py::str(py::type::of(item).attr("__name__")))));
}

/// The i-th entry of an optional per-stream list (None, or a list with None entries).
std::optional<DoubleArray> list_entry(const std::optional<py::list>& list, std::size_t i,
                                      std::size_t n, const char* name) {
  if (!list) return std::nullopt;
  PEDTRACK_CHECK(list->size() == n, name, " must have one entry per stream (", n, "), got ",
                 list->size());
  const py::handle item = (*list)[i];
  if (item.is_none()) return std::nullopt;
  return array_item(item, i, name);
}

/// The holder of FrameResult's Python objects: when one is deallocated, its C++ FrameResult goes
/// to a small pool instead of being freed, and Tracker.step (MultiTracker.step: one per stream)
/// fills a pooled one (Tracker::step into a FrameResult reuses its arrays), so its std::vector
/// arrays are not allocated again once they are large enough (the Eigen ones still are when the
/// number of tracks changes). A MOT15 call: 40,045 -> 39,300 instructions (callgrind). A result
/// only the tracker still holds is not pooled but filled again in place (reusable() below). The
/// pool is touched with the GIL held only: the deleter runs when a Python object dies, and step
/// takes a result before it releases the GIL. A NumPy view of a result's array keeps its
/// FrameResult object (and so the storage) alive.
struct FrameResultRecycler {
  /// Dead results kept (not tuned: it affects speed only; a loop that drops each result before
  /// the next step needs one, a MultiTracker one per stream, so streams past this many take new
  /// ones; each keeps its arrays' capacity, at most a few hundred KB at 1,000 tracks).
  static constexpr std::size_t kKept = 64;
  static std::vector<std::unique_ptr<FrameResult>>& pool() {
    static std::vector<std::unique_ptr<FrameResult>> kept;
    return kept;
  }
  void operator()(FrameResult* r) const noexcept {
    std::unique_ptr<FrameResult> owned(r);
    auto& kept = pool();
    if (owned && kept.size() < kKept) kept.push_back(std::move(owned));
  }
};
using FrameResultHolder = std::unique_ptr<FrameResult, FrameResultRecycler>;

/// A FrameResult for Tracker.step: a pooled one, else a new one (call with the GIL held).
FrameResultHolder pooled_frame_result() {
  auto& kept = FrameResultRecycler::pool();
  if (kept.empty()) return FrameResultHolder(new FrameResult());
  FrameResultHolder out(kept.back().release());
  kept.pop_back();
  return out;
}

// Tracker.step's docstring: the signature line CPython reads for a C method (before "--"), then
// the text (all the pybind11 binding takes: it writes its own signature).
#define PEDTRACK_STEP_SIGNATURE                                                                 \
  "step($self, /, boxes, scores, embeddings=None, positions=None, timestamp=None,\n"           \
  "     position_covariances=None)\n--\n\n"
#define PEDTRACK_STEP_TEXT                                                                      \
  "Process one frame (call it for every frame, also with no detections).\n\n"                 \
  "boxes: (N, 4) float64 x1, y1, x2, y2 pixels; scores: (N,); embeddings: (N, D) or None;\n"   \
  "positions: (N, 2) measurement points replacing the box anchor (e.g. ground-plane\n"         \
  "metres) or None; timestamp: seconds, non-decreasing, or None (previous + default_dt);\n"   \
  "position_covariances: (N, 2, 2) covariance of each position, replacing sigma_r in the\n"   \
  "gate, the likelihood and the update, or None.\n"                                            \
  "Returns a FrameResult. Raises ValueError naming the argument and row on bad input;\n"      \
  "the tracker is unchanged then."
constexpr const char* kStepDoc = PEDTRACK_STEP_SIGNATURE PEDTRACK_STEP_TEXT;

/// Tracker.step once its arguments are converted, into `out` (both bindings of step below: a
/// reused or pooled result for Tracker.step, a new one for the oracle Tracker._pybind_step).
void tracker_step(LockedTracker& t, const DoubleArray& boxes, const DoubleArray& scores,
                  const DoubleArray* embeddings, const DoubleArray* positions,
                  std::optional<double> timestamp, const DoubleArray* position_covariances,
                  FrameResult& out) {
  const FrameView view =
      frame_view(boxes, scores, embeddings, positions, timestamp, position_covariances);
  with_lock(t, [&](Tracker& x) {
    x.step(view, bindings::python_interrupt(), out);  // Ctrl-C cancels the step
  });
}

/// The LockedTracker of `self`, a Tracker object (CPython's method descriptor has checked its
/// type). A pybind11 instance of one registered class (a Tracker, or a Python subclass of it)
/// has the simple layout, whose first slot points at the value: read there, without
/// py::cast's type lookup by std::type_info (about 200 instructions a call). Any other layout,
/// or an instance whose __init__ did not run (no value), takes py::cast and its error.
LockedTracker& tracker_of(PyObject* self) {
  auto* inst = reinterpret_cast<py::detail::instance*>(self);
  if (inst->simple_layout && inst->simple_value_holder[0] != nullptr)
    return *static_cast<LockedTracker*>(inst->simple_value_holder[0]);
  return py::handle(self).cast<LockedTracker&>();
}

/// Whether the FrameResult object `result` (a tracker's last_result) may be filled with the next
/// frame in place: the tracker's reference is its only one, so no variable, container or NumPy
/// view of its arrays (a view keeps its FrameResult alive) can see it change, and no weak
/// reference can find it. Refilling saves making one Python object per step and freeing the
/// last (pybind11 registers every instance in a map and unregisters it when it dies): a MOT15
/// call, 27,773 -> 26,306 instructions (callgrind; benchmarks/step_instructions.py). CPython's
/// zip() and dict.items() iterators reuse their result tuples under the same condition.
bool reusable(const py::object& result) {
  return Py_REFCNT(result.ptr()) == 1 &&
         reinterpret_cast<py::detail::instance*>(result.ptr())->weakrefs == nullptr;
}

/// Tracker.step as a CPython vectorcall method (METH_FASTCALL | METH_KEYWORDS): the arguments of
/// the pybind11 binding (kept as Tracker._pybind_step, the oracle of
/// tests/python/test_tracker.py, which fills a new FrameResult, never a pooled one) matched without pybind11's dispatcher. The dispatcher interns
/// every parameter name on each call with keywords (pybind/pybind11#2050) and packs the
/// arguments into a tuple; with a Python function forwarding them positionally (the previous
/// Tracker.step), a MOT15 call spent about 2,200 instructions on calling conventions. Names are
/// matched by identity (CPython interns keyword names in calls) and then by value. Conversions
/// and messages: boxes and scores as pybind11's DoubleArray (forcecast), the optional arrays and
/// timestamp None or converted the same way; a TypeError names the argument.
PyObject* tracker_step_vectorcall(PyObject* self, PyObject* const* args, Py_ssize_t nargsf,
                                  PyObject* kwnames) {
  static constexpr const char* kNames[] = {"boxes",     "scores",    "embeddings",
                                           "positions", "timestamp", "position_covariances"};
  constexpr Py_ssize_t kCount = 6;
  static PyObject* interned[kCount] = {};
  if (interned[kCount - 1] == nullptr) {  // once (with the GIL held); kept for the process
    for (Py_ssize_t k = 0; k < kCount; ++k) {
      if (interned[k] == nullptr) interned[k] = PyUnicode_InternFromString(kNames[k]);
      if (interned[k] == nullptr) return nullptr;  // MemoryError set
    }
  }
  PyObject* given[kCount] = {};
  const Py_ssize_t nargs = PyVectorcall_NARGS(static_cast<std::size_t>(nargsf));
  if (nargs > kCount) {
    PyErr_Format(PyExc_TypeError,
                 "step() takes from 3 to 7 positional arguments but %zd were given", nargs + 1);
    return nullptr;
  }
  for (Py_ssize_t k = 0; k < nargs; ++k) given[k] = args[k];
  const Py_ssize_t nkw = kwnames != nullptr ? PyTuple_GET_SIZE(kwnames) : 0;
  for (Py_ssize_t k = 0; k < nkw; ++k) {
    PyObject* name = PyTuple_GET_ITEM(kwnames, k);
    Py_ssize_t at = 0;
    while (at < kCount && name != interned[at]) ++at;
    if (at == kCount) {
      at = 0;
      while (at < kCount && PyUnicode_Compare(name, interned[at]) != 0) ++at;
    }
    if (at == kCount) {
      PyErr_Format(PyExc_TypeError, "step() got an unexpected keyword argument '%U'", name);
      return nullptr;
    }
    if (given[at] != nullptr) {
      PyErr_Format(PyExc_TypeError, "step() got multiple values for argument '%s'", kNames[at]);
      return nullptr;
    }
    given[at] = args[nargs + k];
  }
  if (given[0] == nullptr || given[1] == nullptr) {
    if (given[0] == nullptr && given[1] == nullptr) {
      PyErr_SetString(PyExc_TypeError,
                      "step() missing 2 required positional arguments: 'boxes' and 'scores'");
    } else {
      PyErr_Format(PyExc_TypeError, "step() missing 1 required positional argument: '%s'",
                   given[0] == nullptr ? kNames[0] : kNames[1]);
    }
    return nullptr;
  }
  try {
    const auto array = [&](Py_ssize_t k, std::optional<DoubleArray>& into) {
      if (given[k] == nullptr || given[k] == Py_None) return;
      into = bindings::double_array(given[k]);
      if (!*into)
        throw py::type_error(std::string("step(): ") + kNames[k] +
                             " must be a float64 array or convertible to one, got " +
                             Py_TYPE(given[k])->tp_name);
    };
    std::optional<DoubleArray> boxes, scores, embeddings, positions, covariances;
    array(0, boxes);
    array(1, scores);
    if (!boxes || !scores)
      throw py::type_error(std::string("step(): ") + (boxes ? "scores" : "boxes") +
                           " must be a float64 array, got None");
    array(2, embeddings);
    array(3, positions);
    array(5, covariances);
    std::optional<double> timestamp;
    if (given[4] != nullptr && given[4] != Py_None) {
      const double v = PyFloat_AsDouble(given[4]);
      if (v == -1.0 && PyErr_Occurred() != nullptr) {
        PyErr_Clear();
        throw py::type_error(std::string("step(): timestamp must be a float or None, got ") +
                             Py_TYPE(given[4])->tp_name);
      }
      timestamp = v;
    }
    LockedTracker& t = tracker_of(self);
    py::object result;
    FrameResult* out = nullptr;
    if (t.last_result && reusable(t.last_result)) {
      // Taken out of the tracker while it is filled: a concurrent step() of the same tracker
      // (from another Python thread) finds none to reuse and makes its own.
      result = std::move(t.last_result);
      out = t.last_value;
    } else {
      FrameResultHolder fresh = pooled_frame_result();
      out = fresh.get();
      result = py::cast(std::move(fresh));
    }
    tracker_step(t, *boxes, *scores, optional_ptr(embeddings), optional_ptr(positions),
                 timestamp, optional_ptr(covariances), *out);
    t.last_result = result;  // (a failed step drops `result`: its storage goes to the pool)
    t.last_value = out;
    return result.release().ptr();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (...) {
    py::detail::try_translate_exceptions();
  }
  return nullptr;
}

PyMethodDef tracker_step_def = {
    "step", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&tracker_step_vectorcall)),
    METH_FASTCALL | METH_KEYWORDS, kStepDoc};

}  // namespace

void bind_tracker(py::module_& m) {
  py::class_<FrameResult, FrameResultHolder>(m, "FrameResult",
                                             "One frame's tracks (K rows) and events.")
      .def_readonly("frame", &FrameResult::frame)
      .def_readonly("timestamp", &FrameResult::timestamp)
      .def_property_readonly("ids", [](const FrameResult& r) { return to_array(r.ids); },
                             "(K,) int64 track ids")
      .def_readonly("boxes", &FrameResult::boxes, "(K, 4) float64 x1, y1, x2, y2")
      .def_readonly("velocities", &FrameResult::velocities, "(K, 2) float64 [unit/s]")
      .def_readonly("positions", &FrameResult::positions,
                    "(K, 2) float64 tracked point in the tracker's frame [unit] (metres on the ground)")
      .def_readonly("existence", &FrameResult::existence, "(K,) JIPDA existence; NaN for GNN")
      .def_property_readonly("hits", [](const FrameResult& r) { return to_array(r.hits); })
      .def_property_readonly("misses", [](const FrameResult& r) { return to_array(r.misses); })
      .def_property_readonly("confirmed",
                             [](const FrameResult& r) { return to_bool_array(r.confirmed); })
      .def_property_readonly("detection", [](const FrameResult& r) { return to_array(r.detection); },
                             "(K,) input row that updated each track, or -1")
      .def_property_readonly("births", [](const FrameResult& r) { return to_array(r.births); })
      .def_property_readonly("deaths", [](const FrameResult& r) { return to_array(r.deaths); })
      .def_property_readonly("cluster_sizes",
                             [](const FrameResult& r) { return to_array(r.cluster_sizes); })
      .def_readonly("approximated_clusters", &FrameResult::approximated_clusters)
      .def_readonly("hypothesis_nodes", &FrameResult::hypothesis_nodes)
      .def_readonly("used_detections", &FrameResult::used_detections)
      .def("__len__", [](const FrameResult& r) { return r.ids.size(); })
      .def("__repr__", [](const FrameResult& r) {
        return "FrameResult(frame=" + std::to_string(r.frame) +
               ", tracks=" + std::to_string(r.ids.size()) +
               ", births=" + std::to_string(r.births.size()) +
               ", deaths=" + std::to_string(r.deaths.size()) + ")";
      });

  py::class_<LockedTracker>(
      m, "Tracker",
      "Multi-pedestrian tracker (exact JIPDA or GNN), one step() per frame.\n\n"
      "Safe to share between Python threads: calls on one Tracker are\n"
      "serialised by its own lock (taken with the GIL released), so\n"
      "concurrent step() calls give the results of some serial order.")
      .def(py::init<const TrackerConfig&>(), py::arg_v("config", TrackerConfig{}, "TrackerConfig()"))
      .def_property_readonly(
          "config",
          [](const LockedTracker& t) {
            return with_lock(t, [](const Tracker& x) { return TrackerConfig(x.config()); });
          },
          "the tracker's TrackerConfig (a copy: changing it does not change the tracker)")
      .def_property_readonly(
          "frame",
          [](const LockedTracker& t) {
            return with_lock(t, [](const Tracker& x) { return x.frame(); });
          },
          "frames stepped since start or reset()")
      .def_property_readonly("num_tracks",
                             [](const LockedTracker& t) {
                               return with_lock(t, [](const Tracker& x) {
                                 return x.tracks().size();
                               });
                             })
      .def(
          "reset", [](LockedTracker& t) { with_lock(t, [](Tracker& x) { x.reset(); }); },
          "Forget all tracks; ids restart at 1.")
      .def(
          "save_state",
          [](const LockedTracker& t) {
            return py::bytes(with_lock(t, [](const Tracker& x) { return x.save_state(); }));
          },
          "A versioned binary checkpoint (bytes) of everything that changes what later steps\n"
          "return: config, tracks, counters, the learned detector model and detection map, the\n"
          "image projection. Tracker.load_state() of it steps bit for bit as this tracker.")
      .def_static(
          "load_state",
          [](const py::bytes& data) { return load_tracker(data); }, py::arg("data"),
          "The tracker a save_state() checkpoint holds. Raises ValueError naming the field, its\n"
          "byte offset and the expected and found values for a truncated, corrupt, foreign or\n"
          "other-version checkpoint.")
      .def(py::pickle(
          [](const LockedTracker& t) {
            return py::make_tuple(
                py::bytes(with_lock(t, [](const Tracker& x) { return x.save_state(); })));
          },
          [](const py::tuple& state) {
            PEDTRACK_CHECK(state.size() == 1 && py::isinstance<py::bytes>(state[0]),
                           "Tracker pickle state must be (bytes,), got a tuple of ", state.size());
            return load_tracker(state[0].cast<py::bytes>());
          }))
      .def(
          "use_image_projection",
          [](LockedTracker& t, const GroundPlane& plane) {
            with_lock(t, [&](Tracker& x) { x.use_image_projection(plane); });
          },
          py::arg("plane"),
          "Place ground-plane tracks (frames with positions) in the image by plane for the\n"
          "occlusion model: the predicted ground position is the foot of a box of the track's\n"
          "filtered size. Kept by reset().")
      .def(
          "apply_camera_motion",
          [](LockedTracker& t, const DoubleArray& affine) {
            const Affine a = pedtrack::bindings::as_affine(affine);
            with_lock(t, [&](Tracker& x) { x.apply_camera_motion(a); });
          },
          py::arg("affine"),
          "Map every track from the previous frame's image coordinates to the current frame's;\n"
          "call it before step() of the current frame. affine: (2, 3) [A | t] with p' = A p + t\n"
          "(OpenCV's convention) or (3, 3) with last row (0, 0, 1). Positions p' = A p + t,\n"
          "velocities A v, covariances T P T^T, box sizes scaled by sqrt|det A|. Raises\n"
          "ValueError (tracker unchanged) unless affine is finite with an invertible A.")
      .def(
          "_pybind_step",
          [](LockedTracker& t, const DoubleArray& boxes, const DoubleArray& scores,
             const std::optional<DoubleArray>& embeddings,
             const std::optional<DoubleArray>& positions, std::optional<double> timestamp,
             const std::optional<DoubleArray>& position_covariances) {
            FrameResultHolder out(new FrameResult());  // never a pooled or reused one
            tracker_step(t, boxes, scores, optional_ptr(embeddings), optional_ptr(positions),
                         timestamp, optional_ptr(position_covariances), *out);
            return out;
          },
          py::arg("boxes"), py::arg("scores"), py::arg("embeddings") = py::none(),
          py::arg("positions") = py::none(), py::arg("timestamp") = py::none(),
          py::arg("position_covariances") = py::none(),
          PEDTRACK_STEP_TEXT);

  {  // Tracker.step: the vectorcall method above (Tracker._pybind_step is the pybind11 binding)
    py::object tracker = m.attr("Tracker");
    auto* type = reinterpret_cast<PyTypeObject*>(tracker.ptr());
    py::object method = py::reinterpret_steal<py::object>(PyDescr_NewMethod(type, &tracker_step_def));
    if (!method) throw py::error_already_set();
    py::setattr(tracker, "step", method);
  }

  py::class_<LockedMultiTracker>(
      m, "MultiTracker",
      "N independent trackers (one per camera or stream) stepped together: step() takes one\n"
      "frame per stream and runs the N Tracker steps on a pool of C++ threads with the GIL\n"
      "released. Stream i gives exactly the FrameResults of a separate Tracker(configs[i]) fed\n"
      "the same frames. Safe to share between Python threads (calls are serialised).")
      .def(py::init<const std::vector<TrackerConfig>&, std::size_t>(), py::arg("configs"),
           py::arg("threads") = 0,
           "One tracker per config; threads: C++ threads stepping them (0: one per core), at\n"
           "most one per stream.")
      .def("__len__", [](const LockedMultiTracker& t) { return t.value.size(); })
      .def_property_readonly("threads",
                             [](const LockedMultiTracker& t) { return t.value.threads(); })
      .def_property_readonly(
          "frames",
          [](const LockedMultiTracker& t) {
            return with_lock(t, [](const MultiTracker& x) {
              std::vector<std::int64_t> out;
              for (std::size_t i = 0; i < x.size(); ++i) out.push_back(x.tracker(i).frame());
              return out;
            });
          },
          "frames stepped by each stream")
      .def_property_readonly(
          "num_tracks",
          [](const LockedMultiTracker& t) {
            return with_lock(t, [](const MultiTracker& x) {
              std::vector<std::size_t> out;
              for (std::size_t i = 0; i < x.size(); ++i)
                out.push_back(x.tracker(i).tracks().size());
              return out;
            });
          },
          "live tracks of each stream")
      .def(
          "reset", [](LockedMultiTracker& t) { with_lock(t, [](MultiTracker& x) { x.reset(); }); },
          "Forget every stream's tracks; ids restart at 1.")
      .def(
          "save_state",
          [](const LockedMultiTracker& t) {
            return py::bytes(with_lock(t, [](const MultiTracker& x) { return x.save_state(); }));
          },
          "A versioned binary checkpoint (bytes) of every stream: each stream's\n"
          "Tracker.save_state(), in stream order. MultiTracker.load_state() of it steps every\n"
          "stream bit for bit as this MultiTracker.")
      .def_static(
          "load_state",
          [](const py::bytes& data, std::size_t threads) {
            return load_multi_tracker(data, threads);
          },
          py::arg("data"), py::arg("threads") = 0,
          "The MultiTracker a save_state() checkpoint holds, on `threads` C++ threads (as the\n"
          "constructor's; not part of the state). Raises ValueError naming the field and byte\n"
          "offset (and the stream, for an error inside one stream's checkpoint).")
      .def(py::pickle(
          [](const LockedMultiTracker& t) {
            return py::make_tuple(
                py::bytes(with_lock(t, [](const MultiTracker& x) { return x.save_state(); })),
                t.value.threads());
          },
          [](const py::tuple& state) {
            PEDTRACK_CHECK(state.size() == 2 && py::isinstance<py::bytes>(state[0]) &&
                               py::isinstance<py::int_>(state[1]),
                           "MultiTracker pickle state must be (bytes, int), got a tuple of ",
                           state.size());
            return load_multi_tracker(state[0].cast<py::bytes>(), state[1].cast<std::size_t>());
          }))
      .def(
          "step",
          [](LockedMultiTracker& t, const py::list& boxes, const py::list& scores,
             const std::optional<py::list>& embeddings, const std::optional<py::list>& positions,
             const std::optional<py::list>& timestamps,
             const std::optional<py::list>& position_covariances) {
            const std::size_t n = t.value.size();
            PEDTRACK_CHECK(boxes.size() == n && scores.size() == n,
                           "boxes and scores must have one entry per stream (", n, "), got ",
                           boxes.size(), " and ", scores.size());
            if (timestamps) {
              PEDTRACK_CHECK(timestamps->size() == n, "timestamps must have one entry per stream (",
                             n, "), got ", timestamps->size());
            }
            // The arrays stay alive (and viewed, not copied) until the step returns.
            std::vector<DoubleArray> held;
            std::vector<std::optional<DoubleArray>> extra;
            held.reserve(2 * n);
            extra.reserve(3 * n);
            std::vector<FrameView> views;
            views.reserve(n);
            for (std::size_t i = 0; i < n; ++i) {
              held.push_back(array_item(boxes[i], i, "boxes"));
              held.push_back(array_item(scores[i], i, "scores"));
              extra.push_back(list_entry(embeddings, i, n, "embeddings"));
              extra.push_back(list_entry(positions, i, n, "positions"));
              extra.push_back(list_entry(position_covariances, i, n, "position_covariances"));
              std::optional<double> ts;
              if (timestamps && !(*timestamps)[i].is_none()) {
                try {
                  ts = py::cast<double>((*timestamps)[i]);
                } catch (const py::cast_error&) {
                  throw InvalidArgument(detail::concat("stream ", i, ": ",
                                                       "timestamp must be a number or None"));
                }
              }
              try {  // the stream's prefix is written only for a message
                views.push_back(frame_view(held[2 * i], held[2 * i + 1],
                                           optional_ptr(extra[3 * i]),
                                           optional_ptr(extra[3 * i + 1]), ts,
                                           optional_ptr(extra[3 * i + 2])));
              } catch (const InvalidArgument& e) {
                throw InvalidArgument(detail::concat("stream ", i, ": ", e.what()));
              }
            }
            // Pooled results, filled in place (as Tracker.step's).
            std::vector<FrameResultHolder> results;
            std::vector<FrameResult*> into;
            results.reserve(n);
            into.reserve(n);
            for (std::size_t i = 0; i < n; ++i) {
              results.push_back(pooled_frame_result());
              into.push_back(results.back().get());
            }
            with_lock(t, [&](MultiTracker& x) { x.step(views, into); });
            py::list out(n);
            for (std::size_t i = 0; i < n; ++i)
              PyList_SET_ITEM(out.ptr(), static_cast<Py_ssize_t>(i),
                              py::cast(std::move(results[i])).release().ptr());
            return out;
          },
          py::arg("boxes"), py::arg("scores"), py::arg("embeddings") = py::none(),
          py::arg("positions") = py::none(), py::arg("timestamps") = py::none(),
          py::arg("position_covariances") = py::none(),
          "Step every stream by one frame. boxes, scores: one (N_i, 4) and (N_i,) array per\n"
          "stream (empty arrays for a stream without detections); embeddings, positions,\n"
          "position_covariances ((N_i, 2, 2), as Tracker.step's): None or one array (or None)\n"
          "per stream; timestamps: None or one float (or None) per stream.\n"
          "Returns a list of FrameResult, one per stream. Raises ValueError naming the stream,\n"
          "with no tracker changed, on bad input.");
}
