#pragma once
// Many streams in one process: N independent Trackers (one per camera or sequence) stepped
// together, one frame each, on a fixed pool of C++ threads.
//
// The streams share nothing (each Tracker owns its tracks, its learned detector model and its
// scratch), so stepping them concurrently needs no lock and gives, stream by stream, exactly the
// FrameResults of N separate Trackers stepped one after another: the only shared object is the
// WorkerPool, which hands out stream indices. A call is all-or-nothing at the input check: every
// frame is validated against its tracker before any tracker changes, and a bad frame throws
// InvalidArgument naming the stream. A step that fails later (an exception from the engine) is
// rethrown after every other stream has finished its step; the other streams keep that frame.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/io/checkpoint.hpp"
#include "pedtrack/runtime/tracker.hpp"

namespace pedtrack {

/// A fixed pool of worker threads that runs one batch of indexed tasks at a time:
/// run(n, task) calls task(i) once for every i in [0, n), on the workers and on the calling
/// thread, and returns when all are done. Indices are handed out one at a time (an atomic
/// counter), so a slow stream does not hold up the others. Not reentrant: one run() at a time
/// (MultiTracker's callers serialise it).
class WorkerPool {
 public:
  /// `threads` in all, the calling thread included (0 or 1: no workers, run() is a plain loop).
  explicit WorkerPool(std::size_t threads) {
    for (std::size_t i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (auto& worker : workers_) worker.join();
  }

  /// Threads that run tasks, the caller included.
  std::size_t threads() const noexcept { return workers_.size() + 1; }

  /// Calls task(i) for every i in [0, n); task must not throw.
  void run(std::size_t n, const std::function<void(std::size_t)>& task) {
    if (workers_.empty() || n <= 1) {
      for (std::size_t i = 0; i < n; ++i) task(i);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = &task;
      count_ = n;
      next_.store(0);
      pending_ = workers_.size();
      ++generation_;
    }
    start_.notify_all();
    drain(task, n);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    task_ = nullptr;
  }

 private:
  void drain(const std::function<void(std::size_t)>& task, std::size_t n) {
    for (std::size_t i = next_.fetch_add(1); i < n; i = next_.fetch_add(1)) task(i);
  }

  // Every worker takes part in every batch once (run() waits for all of them), so a worker never
  // misses a generation.
  void work() {
    std::uint64_t seen = 0;
    for (;;) {
      const std::function<void(std::size_t)>* task = nullptr;
      std::size_t n = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        task = task_;
        n = count_;
      }
      drain(*task, n);
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

/// N independent Trackers stepped together (one frame per stream per call) on a WorkerPool.
class MultiTracker {
 public:
  /// One tracker per config. `threads`: 0 picks std::thread::hardware_concurrency(); at most
  /// one thread per stream is used.
  explicit MultiTracker(const std::vector<TrackerConfig>& configs, std::size_t threads = 0)
      : pool_(pool_threads(configs.size(), threads)) {
    PEDTRACK_CHECK(!configs.empty(), "MultiTracker needs at least one stream (one config)");
    trackers_.reserve(configs.size());
    for (std::size_t i = 0; i < configs.size(); ++i) {
      try {
        trackers_.emplace_back(configs[i]);
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(detail::concat("configs[", i, "]: ", e.what()));
      }
    }
  }

  /// The given trackers as streams 0, 1, ... (moved in: each keeps its state and config).
  explicit MultiTracker(std::vector<Tracker> trackers, std::size_t threads = 0)
      : pool_(pool_threads(trackers.size(), threads)), trackers_(std::move(trackers)) {
    PEDTRACK_CHECK(!trackers_.empty(), "MultiTracker needs at least one stream (one tracker)");
  }

  /// A versioned binary checkpoint of every stream: one Tracker::save_state() per stream in
  /// stream order (the format: pedtrack/io/checkpoint.hpp). load_state() of it steps every stream
  /// bit for bit as this MultiTracker; the thread count is not state (results do not depend on
  /// it) and is chosen again on loading.
  std::string save_state() const {
    std::vector<std::string> streams;
    streams.reserve(trackers_.size());
    for (const Tracker& tracker : trackers_) streams.push_back(tracker.save_state());
    return checkpoint::seal_streams(streams);
  }

  /// The MultiTracker a save_state() checkpoint holds, on `threads` threads (as the
  /// constructor's). Throws InvalidArgument naming the field and byte offset for a truncated,
  /// corrupt, foreign or other-version checkpoint; a stream's error starts "stream i (its
  /// checkpoint starts at byte B): " and gives offsets from B.
  static MultiTracker load_state(std::string_view bytes, std::size_t threads = 0) {
    return MultiTracker(load_streams(bytes), threads);
  }

  /// The streams' trackers of a save_state() checkpoint, in stream order (what load_state
  /// builds its MultiTracker from), with load_state's checks and messages.
  static std::vector<Tracker> load_streams(std::string_view bytes) {
    const std::vector<checkpoint::StreamBytes> streams = checkpoint::open_streams(bytes);
    std::vector<Tracker> trackers;
    trackers.reserve(streams.size());
    for (std::size_t i = 0; i < streams.size(); ++i) {
      try {
        trackers.push_back(Tracker::load_state(streams[i].bytes));
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(detail::concat("stream ", i, " (its checkpoint starts at byte ",
                                             streams[i].offset, "): ", e.what()));
      }
    }
    return trackers;
  }

  std::size_t size() const noexcept { return trackers_.size(); }
  std::size_t threads() const noexcept { return pool_.threads(); }
  const Tracker& tracker(std::size_t stream) const { return trackers_.at(stream); }

  /// Forget every stream's tracks (Tracker::reset for each).
  void reset() {
    for (auto& tracker : trackers_) tracker.reset();
  }

  /// Steps stream i with frames[i] for every i (one frame per stream; pass an empty frame for a
  /// stream without detections). Returns the FrameResults in stream order. Throws
  /// InvalidArgument, with no tracker changed, when the number of frames is not size() or a frame
  /// is invalid for its tracker (the message starts "stream i: ").
  std::vector<FrameResult> step(const std::vector<FrameView>& frames) {
    std::vector<FrameResult> results(frames.size());
    std::vector<FrameResult*> out(results.size());
    for (std::size_t i = 0; i < results.size(); ++i) out[i] = &results[i];
    step(frames, out);
    return results;
  }

  /// step() into out[i] for stream i (Tracker::step into a FrameResult: every field overwritten,
  /// its storage reused), so a caller that keeps its results allocates nothing once their arrays
  /// are large enough. The same checks; when step throws, the results are unspecified.
  void step(const std::vector<FrameView>& frames, const std::vector<FrameResult*>& out) {
    PEDTRACK_CHECK(frames.size() == trackers_.size(), "MultiTracker.step needs one frame per "
                   "stream: ", trackers_.size(), " streams, got ", frames.size(), " frames");
    PEDTRACK_CHECK(out.size() == frames.size(), "MultiTracker.step needs one result per stream: ",
                   frames.size(), " streams, got ", out.size(), " results");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      PEDTRACK_CHECK(out[i] != nullptr, "MultiTracker.step: result ", i, " is null");
      try {
        validate_frame(frames[i], trackers_[i].embedding_dim(), trackers_[i].last_timestamp());
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(detail::concat("stream ", i, ": ", e.what()));
      }
    }
    errors_.assign(frames.size(), nullptr);
    const Interrupt never;
    pool_.run(frames.size(), [&](std::size_t i) {
      try {
        trackers_[i].step(frames[i], never, *out[i]);
      } catch (...) {
        errors_[i] = std::current_exception();
      }
    });
    std::exception_ptr first;
    for (const auto& error : errors_)
      if (error && !first) first = error;
    errors_.clear();  // the storage stays; no exception is kept alive
    if (first) std::rethrow_exception(first);
  }

 private:
  static std::size_t pool_threads(std::size_t streams, std::size_t threads) {
    const std::size_t wanted =
        threads > 0 ? threads : std::max<std::size_t>(1, std::thread::hardware_concurrency());
    return std::max<std::size_t>(1, std::min(wanted, streams));
  }

  WorkerPool pool_;
  std::vector<Tracker> trackers_;
  std::vector<std::exception_ptr> errors_;  ///< per stream, of the last step (storage kept)
};

}  // namespace pedtrack
