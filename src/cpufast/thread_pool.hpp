// A small persistent thread pool for the CPU fast path: `threads - 1` workers that sleep between
// calls, and a parallelFor in which the calling thread takes part. Work is handed out in chunks
// from an atomic counter, so a thread slowed down by other load on a shared machine simply takes
// fewer chunks, and the caller never waits for a worker that has not woken up yet. Where chunk
// boundaries fall never changes a result: every kernel computes each element on its own.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace vkrot::cpufast {

class ThreadPool {
 public:
  // The body of a parallel loop: processes elements [begin, end).
  using RangeFn = void (*)(const void* context, std::size_t begin, std::size_t end);

  // `threads` in total, the caller included; 0 means std::thread::hardware_concurrency().
  explicit ThreadPool(unsigned threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Threads that take part in a loop, the caller included.
  unsigned size() const { return static_cast<unsigned>(workers_.size()) + 1; }

  // Runs fn(context, begin, end) over [0, n) in chunks of `chunk` elements (the last one may be
  // shorter), on the caller and the workers, and returns when all are done. Thread-safe: the
  // workers serve one loop at a time; a caller that finds them busy with another's loop runs
  // its own loop alone on its thread, so that concurrent callers never put more threads to work
  // than the pool's workers plus the callers themselves (no oversubscription, no queueing
  // behind a long loop). Results are the same either way.
  void parallelFor(std::size_t n, std::size_t chunk, RangeFn fn, const void* context);

  // The same with a callable f(begin, end).
  template <class F>
  void parallelFor(std::size_t n, std::size_t chunk, const F& f) {
    parallelFor(
        n, chunk,
        [](const void* c, std::size_t b, std::size_t e) { (*static_cast<const F*>(c))(b, e); }, &f);
  }

 private:
  struct Job;
  static void work(Job& job);
  void workerLoop();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;  // a new job, or stop
  std::condition_variable done_;  // a worker left the job
  std::uint64_t generation_ = 0;  // bumped for every job; guarded by mutex_
  Job* job_ = nullptr;            // the current job, guarded by mutex_
  bool stop_ = false;
};

// Calls with fewer elements than this run on the calling thread only (waking the pool costs
// more than it saves).
inline constexpr std::size_t kParallelThreshold = std::size_t(1) << 16;

// Runs f(begin, end) over [0, n): right here when n is below kParallelThreshold, else on the
// pool in chunks that are multiples of 64 elements (whole cache lines in every layout), about 8
// per thread so that a thread slowed by other load can be made up for.
template <class F>
void forRange(ThreadPool& pool, std::size_t n, const F& f) {
  if (n < kParallelThreshold || pool.size() == 1) {
    f(std::size_t(0), n);
    return;
  }
  std::size_t chunk = (n / (8 * std::size_t(pool.size())) + 63) / 64 * 64;
  chunk = chunk < 16384 ? 16384 : (chunk > (std::size_t(1) << 20) ? std::size_t(1) << 20 : chunk);
  pool.parallelFor(n, chunk, f);
}

}  // namespace vkrot::cpufast
