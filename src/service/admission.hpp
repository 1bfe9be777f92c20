// Admission of requests: a budget of bytes queued or running at once (--max-queue-bytes; a
// request that does not fit is refused at once with RESOURCE_EXHAUSTED, so memory never grows
// without bound), and the pool of worker threads that run admitted requests on the Engine in
// arrival order (each worker blocks in one Engine call, so concurrent small calls reach the
// engine together and it batches them). Deadlines and cancellation are checked by the caller's
// task when a worker picks it up (CallControl, rotation_service.cpp).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace vkrot::service {

// The byte budget. Thread-safe.
class Admission {
 public:
  explicit Admission(std::uint64_t maxBytes) : maxBytes_(maxBytes) {}

  // A place in the budget; gives its bytes back when destroyed or released. Move-only.
  class Ticket {
   public:
    Ticket() = default;
    Ticket(Admission* owner, std::uint64_t bytes) : owner_(owner), bytes_(bytes) {}
    Ticket(Ticket&& o) noexcept : owner_(o.owner_), bytes_(o.bytes_) { o.owner_ = nullptr; }
    Ticket& operator=(Ticket&& o) noexcept;
    ~Ticket() { release(); }
    void release();
    std::uint64_t bytes() const { return bytes_; }

   private:
    Admission* owner_ = nullptr;
    std::uint64_t bytes_ = 0;
  };

  // A ticket for `bytes`, or nullopt when they do not fit now (or ever: more than the budget).
  std::optional<Ticket> tryAdmit(std::uint64_t bytes);
  std::uint64_t maxBytes() const { return maxBytes_; }
  std::uint64_t bytesInUse() const { return bytes_.load(); }
  std::int64_t requests() const { return requests_.load(); }

 private:
  void give(std::uint64_t bytes);
  const std::uint64_t maxBytes_;
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::int64_t> requests_{0};
};

// One admitted unit of work: `run` on a worker, or `refuse` if the pool gives it up (drain).
struct Task {
  std::function<void()> run;
  std::function<void()> refuse;
};

// Worker threads running Tasks first in, first out. Thread-safe.
class WorkPool {
 public:
  explicit WorkPool(unsigned threads);
  ~WorkPool();  // stop()
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  void submit(Task task);
  // Calls `refuse` of every task not yet started and drops them; returns how many.
  std::size_t refuseQueued();
  // Tasks waiting or running.
  std::size_t pending() const;
  // Finishes the queued tasks, then joins the workers. Idempotent.
  void stop();

 private:
  void loop();
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  std::size_t running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace vkrot::service
