#include "cpufast/thread_pool.hpp"

#include <algorithm>

namespace vkrot::cpufast {

struct ThreadPool::Job {
  RangeFn fn;
  const void* context;
  std::size_t n, chunk;
  std::atomic<std::size_t> next{0};  // first unclaimed element
  std::atomic<std::size_t> done{0};  // elements finished
  unsigned users = 0;                // workers holding a pointer to this job; guarded by mutex_
};

ThreadPool::ThreadPool(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  workers_.reserve(threads - 1);
  for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work(Job& job) {
  for (;;) {
    const std::size_t begin = job.next.fetch_add(job.chunk, std::memory_order_relaxed);
    if (begin >= job.n) return;
    const std::size_t end = std::min(job.n, begin + job.chunk);
    job.fn(job.context, begin, end);
    job.done.fetch_add(end - begin, std::memory_order_release);
  }
}

void ThreadPool::parallelFor(std::size_t n, std::size_t chunk, RangeFn fn, const void* context) {
  if (n == 0) return;
  chunk = std::max<std::size_t>(chunk, 1);
  if (workers_.empty() || n <= chunk) {
    fn(context, 0, n);
    return;
  }
  Job job{fn, context, n, chunk};
  {
    std::unique_lock lock(mutex_);
    if (job_ != nullptr) {
      // The workers are on another caller's loop.
      lock.unlock();
      fn(context, 0, n);
      return;
    }
    job_ = &job;
    ++generation_;
  }
  wake_.notify_all();
  work(job);
  // Wait for the chunks others claimed, and until no worker still holds the job; a worker that
  // has not woken up yet will find no job and go back to sleep.
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return job.done.load(std::memory_order_acquire) == n && job.users == 0; });
  job_ = nullptr;
}

void ThreadPool::workerLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    Job* job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || (job_ != nullptr && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      job = job_;
      ++job->users;
    }
    work(*job);
    {
      std::lock_guard lock(mutex_);
      --job->users;
    }
    done_.notify_all();
  }
}

}  // namespace vkrot::cpufast
